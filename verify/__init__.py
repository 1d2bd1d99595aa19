"""Verification harness: generated code against an independent numpy reference and
finite differences. Never imports derive/ (the derivation it checks)."""
