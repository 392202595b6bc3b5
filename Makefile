# specpoly: `make demo` and `make test` bootstrap everything on a fresh Debian machine.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
SPECPOLY := $(VENV)/bin/specpoly
BUILD := build
JOBS ?= $(shell nproc)
STAMP := $(VENV)/.requirements.stamp
CHAINS ?= R,T,RR,RT,TR,TT,RRR

.PHONY: all bootstrap generate build test test-cpp test-py demo bench tradeoff stability gallery reference lint format clean

all: build

$(STAMP): requirements.txt pyproject.toml scripts/bootstrap.sh
	@scripts/bootstrap.sh

bootstrap: $(STAMP)
	@scripts/bootstrap.sh

generate: $(STAMP)
	$(SPECPOLY) generate --chains $(CHAINS)

$(BUILD)/build.ninja: $(STAMP) runtime/CMakeLists.txt
	cmake -S runtime -B $(BUILD) -G Ninja -DPython_EXECUTABLE=$(abspath $(PY)) >/dev/null

build: bootstrap $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure
	$(PY) -m pytest -q

demo: build
	$(SPECPOLY) render pool -o $(BUILD)/demo/pool

gallery: build
	$(SPECPOLY) gallery --out docs/gallery --markdown docs/rendering.md

# Brute-force references for a caustic scene (photons) and the glint scene (sphere lights).
reference: build
	$(SPECPOLY) reference pool -o docs/gallery/reference-pool --width 256 --height 256 \
		--photons 30000000 --samples 2
	$(SPECPOLY) reference glints -o docs/gallery/reference-glints --width 128 --height 128 \
		--light-radius 0.04 --samples 48 --block 32

bench: build
	$(SPECPOLY) bench --chain $(CHAINS) --precision double,float --settings --batched --markdown docs/benchmarks.md

tradeoff: build
	$(SPECPOLY) bench --tradeoff --chain R,T,RR,TT --plot docs/tradeoff.png --markdown docs/tradeoff.md

stability: build
	$(SPECPOLY) bench --stability --markdown docs/stability.md

lint: bootstrap
	$(VENV)/bin/ruff check generator tests
	$(VENV)/bin/ruff format --check generator tests
	clang-format --dry-run -Werror $$(git ls-files 'runtime/*.cpp' 'runtime/*.hpp' 'tests/*.cpp')

format: bootstrap
	$(VENV)/bin/ruff format generator tests
	clang-format -i $$(git ls-files 'runtime/*.cpp' 'runtime/*.hpp' 'tests/*.cpp')

clean:
	rm -rf $(BUILD) generator/specpoly/_specpoly*.so
