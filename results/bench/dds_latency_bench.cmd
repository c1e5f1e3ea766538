build/bench/dds_latency_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_out=results/bench/dds_latency_bench.json --benchmark_out_format=json
