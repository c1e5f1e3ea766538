build/bench/dinov2_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_out=results/bench/dinov2_bench.json --benchmark_out_format=json
