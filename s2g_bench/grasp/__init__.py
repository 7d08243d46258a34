"""Grasp rectangles, their metric and their training maps: the layer below every user.

``rectangle`` (the action format's geometry), ``metrics`` (the IoU and angle rule, S / U / H)
and ``maps`` (rectangles to training maps and predicted maps back to rectangles) import only
numpy, scipy, OpenCV and :mod:`s2g_bench.errors`, so the simulation, the data, the models, the
trainers and the benchmark all import them downward and never sideways from one another
(``tests/test_imports.py`` checks it).
"""
