"""Benchmarks of btnav against its peers; ``python -m bench`` runs them all, ``python -m bench.NAME`` one."""
