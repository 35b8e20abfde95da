-- Run a benchmark and print its figures: xgrasp bench NAME (see xgrasp bench --help)
require("cli").dispatch("bench", "bench", "benchmarks", arg)
