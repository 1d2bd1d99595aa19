"""The HMI of the thesis: a local web page that draws, jogs and simulates a generated robot arm.

`python -m hmi ROBOT` (or `dhgen view ROBOT`, `make view`) serves it on 127.0.0.1; the models
behind it are the generated numpy functions in generated/python/.
"""
