"""Benchmarks that print ratios against a peer measured in the same run (``anthro-stack bench``)."""
