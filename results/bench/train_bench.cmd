build/bench/train_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_out=results/bench/train_bench.json --benchmark_out_format=json
