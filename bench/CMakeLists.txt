# Benchmarks print their stage's own unit (particle-steps/s, ...) for 1 and 2 threads.
