# Convenience targets; the scripts are what the README and CI call.
.PHONY: run test bench format
run:
	bash scripts/quickstart.sh
test:
	bash scripts/test.sh
bench:
	cmake --build build -j2 --target roboplace_bench && ./build/bench/roboplace_bench
format:
	clang-format -i $$(git ls-files '*.h' '*.cc')
