"""The cases of tools/bench.py, one module each (its docstring says what each measures): ``throughput``
(and ``streams``), ``protocol`` (``study``, ``steady``), ``solver``, ``ttf`` and the saved curves' plots and
tables (``curves``); ``timing`` holds what they share."""
