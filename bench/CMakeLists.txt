# Benchmarks print tables; they are never run as tests. See bench/README.md.
