build/bench/semantic_field_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_out=results/bench/semantic_field_bench.json --benchmark_out_format=json
