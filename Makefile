# The two commands of the README. Both run the same idempotent set-up first.
.PHONY: setup demo test lint clean

setup:
	@bash tools/setup.sh

demo: setup
	@bash tools/demo.sh

test: setup
	@bash tools/test.sh

lint: setup
	.venv/bin/ruff check .
	.venv/bin/mypy sampex_att_ros

clean:
	rm -rf build .venv .pytest_cache .mypy_cache .ruff_cache
