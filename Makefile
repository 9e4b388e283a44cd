# RoSi3D — the two commands of the README.
#   make demo   install what is missing, build in release mode, plan the demo into ./out/demo
#   make test   install what is missing, run every check and test (what CI runs)

SHELL := /bin/bash
export PATH := $(HOME)/.cargo/bin:$(PATH)
CARGO ?= cargo
OUT ?= out/demo

.PHONY: demo test deps build-release fmt-check clippy unit-tests doc-tests docs bench-build

deps:
	@bash scripts/install-deps.sh

build-release: deps
	$(CARGO) build --release --locked -p rosi_cli -p rosi_cad --bins

demo: build-release
	./target/release/rosi3d demo --out $(OUT)
	@echo
	@echo "Results are in $(OUT)/ — open $(OUT)/report.html in a browser; report.json has every figure."

fmt-check:
	$(CARGO) fmt --all -- --check

clippy:
	$(CARGO) clippy --locked --workspace --all-targets -- -D warnings

unit-tests:
	@if command -v cargo-nextest >/dev/null 2>&1; then \
	  $(CARGO) nextest run --locked --workspace --no-fail-fast; \
	else \
	  $(CARGO) test --locked --workspace --no-fail-fast --lib --bins --tests; \
	fi

doc-tests:
	$(CARGO) test --locked --workspace --doc

docs:
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --locked --workspace --no-deps

bench-build:
	$(CARGO) bench --locked --workspace --no-run

test: deps fmt-check clippy unit-tests doc-tests docs bench-build
	@echo "make test: all checks passed"
