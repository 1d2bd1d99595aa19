"""The infix printer shared by every target; each target's printer (targets/<lang>/printer.py)
says how literals, inputs and calls are spelt. Printers turn IR nodes into text, nothing else."""

from __future__ import annotations

from derive.optimise.ir import Call, Div, Macro, Neg, Node, Num, Prod, Ref, Sum


class Printer:
    """Infix printing shared by C and Python: the same tree, the same parenthesisation, so
    that every target evaluates the expressions in the same order."""

    def literal(self, value: float) -> str:
        raise NotImplementedError

    def input_ref(self, name: str, index: int) -> str:
        raise NotImplementedError

    def call(self, fn: str) -> str:
        raise NotImplementedError

    def select(self, condition: str, a: str, b: str) -> str:
        """a if condition > 0 else b."""
        raise NotImplementedError

    def finite(self, x: str) -> str:
        """1 if x is finite else 0 (NaN and infinities give 0)."""
        raise NotImplementedError

    def macro(self, name: str) -> str:
        """A precision-dependent constant: Python modules define it at module level."""
        return name

    def print(self, node: Node) -> str:
        match node:
            case Num(value):
                text = self.literal(abs(value))
                return f"(-{text})" if value < 0 else text
            case Ref(name, None):
                return name
            case Macro(name):
                return self.macro(name)
            case Call("finite", (x,)):
                return self.finite(self.print(x))
            case Ref(name, index):
                assert index is not None
                return self.input_ref(name, index)
            case Call("select", (condition, a, b)):
                return self.select(self.print(condition), self.print(a), self.print(b))
            case Call(fn, args):
                return f"{self.call(fn)}({', '.join(self.print(a) for a in args)})"
            case Neg(arg):
                return "-" + self._wrap(arg, _is_atom(arg) or isinstance(arg, Prod | Div))
            case Prod(factors):
                return " * ".join(self._wrap(f, _is_atom(f)) for f in factors)
            case Div(num, den):
                left = self._wrap(num, _is_atom(num) or isinstance(num, Prod))
                return f"{left} / {self._wrap(den, _is_atom(den))}"
            case Sum(terms):
                sign, first = terms[0]
                parts = [("-" if sign < 0 else "") + self._wrap(first, not isinstance(first, Sum))]
                for sign, term in terms[1:]:
                    simple = not isinstance(term, Sum | Neg)
                    parts.append(("- " if sign < 0 else "+ ") + self._wrap(term, simple))
                return " ".join(parts)
        raise TypeError(f"unknown node {node!r}")

    def _wrap(self, node: Node, bare: bool) -> str:
        text = self.print(node)
        return text if bare else f"({text})"


def _is_atom(node: Node) -> bool:
    return isinstance(node, Ref | Call) or (isinstance(node, Num) and node.value >= 0)


def python_float(value: float) -> str:
    """Shortest repr that round-trips the double (repr precision), always with a dot or e."""
    text = repr(float(value))
    return text if any(ch in text for ch in ".en") else text + ".0"
