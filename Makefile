# RoSi3D — the two commands of the README.
#   make demo   install what is missing, build in release mode, plan the demo into ./out/demo
#   make test   install what is missing, run every check and test (what CI runs)

SHELL := /bin/bash
export PATH := $(HOME)/.cargo/bin:$(PATH)
CARGO ?= cargo
OUT ?= out/demo

.PHONY: demo test deps build-release fmt-check clippy unit-tests doc-tests docs bench-build web-build web-test

deps:
	@bash scripts/install-deps.sh

# The front end (web/dist), embedded into rosi3d by crates/rosi_web/build.rs when present.
web-build: deps
	cd web && npm run build

build-release: deps web-build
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

# Browser end-to-end tests: rosi3d (dev build, front end embedded) serves a fresh demo folder;
# Playwright drives Debian's headless Chromium. Screenshots go to target/web-e2e/.
WEB_E2E := $(abspath $(or $(CARGO_TARGET_DIR),target))
web-test: deps web-build
	$(CARGO) build --locked -p rosi_cli --bin rosi3d
	rm -rf $(WEB_E2E)/web-e2e && mkdir -p $(WEB_E2E)/web-e2e
	$(WEB_E2E)/debug/rosi3d demo --out $(WEB_E2E)/web-e2e/demo > $(WEB_E2E)/web-e2e/demo.log
	cd web && node tests/e2e.mjs --rosi3d $(WEB_E2E)/debug/rosi3d --folder $(WEB_E2E)/web-e2e/demo \
	  --artifacts $(WEB_E2E)/web-e2e/screenshots

test: deps fmt-check clippy unit-tests doc-tests docs bench-build web-test
	@echo "make test: all checks passed"
