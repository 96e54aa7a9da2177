"""Run every benchmark module in turn: python -m bench."""

import importlib

#: The benchmark modules; each has a main() that prints its tables.
MODULES = ["bench.planning", "bench.bigfloor", "bench.ticks", "bench.view", "bench.soak", "bench.kidnap", "bench.fuzz"]

for name in MODULES:
    importlib.import_module(name).main()
