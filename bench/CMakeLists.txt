# Benchmark programs arrive with the tracer; see bench/README.md.
