build/bench/twin_policy_step_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_out=results/bench/twin_policy_step_bench.json --benchmark_out_format=json
