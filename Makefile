# Build, test and reproduce the replication. `make replicate` and `make test`
# are the two commands a fresh Debian machine needs; both install what is
# missing first (`make deps`).

CARGO ?= cargo
OUT ?= results
# Debian packages the build needs: libode (the physics engine, with its
# pkg-config file), libclang (for bindgen), pkg-config, a C compiler, the
# DejaVu font that the figures are labelled with, Python's venv (the tests that
# replay the MJCF export in MuJoCo and the OpenSim export in OpenSim install the
# mujoco and opensim packages into one each; tests/python.rs and `make python`
# install our own package, which needs no Python headers: PyO3 compiles no C
# and an abi3 extension links no libpython, only libode) and
# GNU parallel (the test of sharded sweeps with it).
DEB_PACKAGES := libode-dev libclang-dev pkg-config gcc fonts-dejavu-core python3-venv parallel

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

PREFIX ?= /usr/local
DESTDIR ?=

# The CPU level the release builds target: x86-64-v3 where this machine has
# it (AVX2: the batched engine's four lanes in one instruction instead of two
# SSE2 halves; 1.3-1.4x faster searches), the default x86-64 otherwise. The
# outputs are the same bytes either way: Rust fuses no multiply and add
# unless asked and the code asks nowhere (`make simd-check` compares the two
# builds). `make release TARGET_CPU=` builds a binary for any x86-64 machine.
TARGET_CPU ?= $(shell sh scripts/target-cpu.sh)
RELEASE_RUSTFLAGS := $(strip $(RUSTFLAGS) $(if $(TARGET_CPU),-C target-cpu=$(TARGET_CPU)))
RELEASE_CARGO := $(if $(RELEASE_RUSTFLAGS),RUSTFLAGS="$(RELEASE_RUSTFLAGS)") $(CARGO)

.PHONY: simd-check all deps build release install uninstall test python wheel bench-python rl-check man replicate extended optimal animate slurm-check parallel-check assess fidelity xval sweep calibrate bench valgrind fuzz fmt clippy doc clean

all: build

deps:
	@missing=""; \
	for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	else \
	  echo "make deps: all Debian packages present ($(DEB_PACKAGES))"; \
	fi

build: deps
	$(CARGO) build --workspace

release: deps
	$(RELEASE_CARGO) build --release --bin reach

# The release binary, its man pages and its bash, zsh and fish completions
# under $(DESTDIR)$(PREFIX) (default /usr/local: bin/reach,
# share/man/man1/, share/bash-completion/completions/reach,
# share/zsh/site-functions/_reach, share/fish/vendor_completions.d/).
# `make install PREFIX=$$HOME/.local` installs for one user. It builds
# nothing, so that `make release && sudo make install` builds as the user
# and only copies as root.
install:
	bash scripts/install.sh target/release/reach "$(DESTDIR)" "$(PREFIX)"

uninstall:
	rm -f "$(DESTDIR)$(PREFIX)/bin/reach" "$(DESTDIR)$(PREFIX)"/share/man/man1/reach.1 \
	  "$(DESTDIR)$(PREFIX)"/share/man/man1/reach-*.1 \
	  "$(DESTDIR)$(PREFIX)/share/bash-completion/completions/reach" \
	  "$(DESTDIR)$(PREFIX)/share/zsh/site-functions/_reach" \
	  "$(DESTDIR)$(PREFIX)/share/fish/vendor_completions.d/reach.fish"

# The toy control law of the tests (feature toy-law, src/config/laws/zero.rs)
# is linted and run through every part by tests/toy_law.rs; the Python tests
# build their extension with it (tests/python.rs).
test: deps
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	$(CARGO) clippy -p tacit-reach --lib --test toy_law --features toy-law -- -D warnings
	$(CARGO) test --workspace
	$(CARGO) test -p tacit-reach --features toy-law --test toy_law
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps

# The Python package (python/: `import tacit_reach`, with the Gymnasium
# environment) built in release by maturin and installed with pip into the
# active virtual environment ($$VIRTUAL_ENV), or else into
# target/python-venv (made when missing; then use
# target/python-venv/bin/python). Needs cargo and the package index. pip
# runs verbose: the release build takes minutes, and its progress shows.
PYTHON_VENV ?= $(if $(VIRTUAL_ENV),$(VIRTUAL_ENV),target/python-venv)
python: deps
	@[ -x "$(PYTHON_VENV)/bin/python" ] || python3 -m venv "$(PYTHON_VENV)"
	"$(PYTHON_VENV)/bin/python" -m pip install --verbose "./python[gym]"
	@echo "make python: installed tacit_reach into $(PYTHON_VENV) ($(PYTHON_VENV)/bin/python)"

# A wheel anyone can install: `pip install target/wheels/tacit_reach-*.whl`
# on x86-64 Linux with CPython >= 3.9, no Rust and no libode needed. maturin
# builds it in release for the baseline x86-64 (not this machine's CPU
# level), stripped, and repairs it for manylinux (its own auditwheel):
# libode and libccd are copied into the wheel (tacit_reach.libs/) and the
# extension is pointed at them. maturin and patchelf come from the package
# index into $(WHEEL_VENV). tests/wheel.rs installs the wheel into a fresh
# venv and runs README's example without cargo on PATH.
WHEEL_VENV ?= target/wheel-venv
WHEEL_DIR ?= target/wheels
wheel: deps
	@[ -x "$(WHEEL_VENV)/bin/maturin" ] && [ -x "$(WHEEL_VENV)/bin/patchelf" ] || \
	  { python3 -m venv "$(WHEEL_VENV)" && "$(WHEEL_VENV)/bin/python" -m pip install --quiet "maturin>=1.5,<2" patchelf; }
	PATH="$(abspath $(WHEEL_VENV))/bin:$$PATH" "$(WHEEL_VENV)/bin/maturin" build --release --strip \
	  --auditwheel repair --out "$(WHEEL_DIR)" --manifest-path python/Cargo.toml
	@echo "make wheel: $$(ls -t "$(WHEEL_DIR)"/tacit_reach-*.whl | head -n 1)"

# The per-step cost of driving the arm from Python (Simulation.step,
# ReachEnv.step, with tacit learning written in Python) against reach run's
# steps per second, and the vector environment at 16 sub-environments
# against Gymnasium's SyncVectorEnv and EnvPool's Pendulum-v1 (EnvPool is
# installed here, about 50 MB), on a release build (python/bench.py;
# docs/python.md and README quote it).
bench-python: python release
	"$(PYTHON_VENV)/bin/python" -m pip install --quiet "envpool>=1.2" || \
	  echo "make bench-python: envpool could not be installed; its row is left out"
	"$(PYTHON_VENV)/bin/python" python/bench.py target/release/reach

# A real agent library on the registered environment (python/rl_check.py):
# Stable-Baselines3's PPO through SubprocVecEnv with spawned workers, the
# wheel of `make wheel` installed beside it in $(RL_VENV). Outside `make
# test`: SB3 pulls PyTorch from the package index with its CUDA libraries
# (the venv is 5.7 GB; about 6 minutes here with the wheel's build), too
# heavy for CI.
RL_VENV ?= target/rl-venv
rl-check: wheel
	@[ -x "$(RL_VENV)/bin/python" ] || python3 -m venv "$(RL_VENV)"
	"$(RL_VENV)/bin/python" -m pip install --quiet "stable-baselines3>=2.3" "gymnasium>=1.1"
	"$(RL_VENV)/bin/python" -m pip install --quiet --force-reinstall --no-deps "$$(ls -t "$(WHEEL_DIR)"/tacit_reach-*.whl | head -n 1)"
	@# Run from a copy: python/ beside the script would shadow the wheel.
	cp python/rl_check.py "$(RL_VENV)/rl_check.py"
	cd "$(RL_VENV)" && bin/python rl_check.py

# The paper with the built-in paper preset (docs/model.md's readings and preliminary
# gains) into $(OUT)/, then the same with the point first in the fidelity
# study's declared order (--preset paper-calibrated) into $(OUT)/calibrated/; each with its
# assessment (report.md, assessment.md); then the experiments beyond the
# paper (`make extended`).
replicate: release
	./target/release/reach replicate --out $(OUT)
	./target/release/reach replicate --preset paper-calibrated --out $(OUT)/calibrated
	./target/release/reach extended --out $(OUT)/extended
	./target/release/reach optimal --out $(OUT)/optimal
	./target/release/reach optimal --preset paper-calibrated --out $(OUT)/calibrated/optimal

# Beyond the paper (docs/extended.md), for the paper and paper-calibrated
# presets on ODE: the interaction-torque decomposition and claim C8, a
# 0.5 kg load at 60 s, lesions of the learned integral at 60 s, and the
# claims at 0.25, 0.5 and 1 Hz, into $(OUT)/extended/ (a few seconds).
extended: release
	./target/release/reach extended --out $(OUT)/extended

# Is tacit learning optimal? (docs/extended.md section 9): the least energy of
# the task's cycle at exact tracking and along a front of tracking
# tolerances, PD, tacit learning and FEL placed against it, for the paper
# preset into $(OUT)/optimal/ and paper-calibrated into
# $(OUT)/calibrated/optimal/ (about 15 s each on 2 cores).
optimal: release
	./target/release/reach optimal --out $(OUT)/optimal
	./target/release/reach optimal --preset paper-calibrated --out $(OUT)/calibrated/optimal

# The last cycle of the calibrated replication as a GIF, PD beside tacit
# learning (after `make replicate`): $(OUT)/calibrated/animation.gif, the
# animation docs/results.md shows (docs/figures/animation.gif).
animate: release
	./target/release/reach animate $(OUT)/calibrated/pd.csv --compare $(OUT)/calibrated/tacit.csv \
	  --preset paper-calibrated --from 57.999 --to 59.999 --fps 12 --out $(OUT)/calibrated/animation.gif

# Sweeps on real schedulers, on this machine: a Slurm job array (as root:
# installs slurm-wlm and munge, starts and stops its own daemons) and GNU
# parallel, each merged and compared byte for byte with the one-machine
# summary, also after a shard killed mid-run, on a sweep of 8 runs of 300 s.
# Both run in `make test` too (tests/cluster.rs).
slurm-check: release
	bash scripts/slurm-check.sh
parallel-check: release
	bash scripts/parallel-check.sh

# The man pages of reach and of each subcommand, generated from the
# command-line definition, into target/man/ (read one with `man -l
# target/man/reach.1`). Shell completions: `reach completions bash`.
man: release
	./target/release/reach man --out target/man

# The assessment of a preset (ASSESS_PRESET, default paper-calibrated):
# range of motion, tracking, feedback share, convergence, engine agreement,
# robustness (docs/fidelity.md), into $(OUT)/assess/.
ASSESS_PRESET ?= paper-calibrated
assess: release
	./target/release/reach assess --preset $(ASSESS_PRESET) --out $(OUT)/assess

# The fidelity study (docs/fidelity.md): gains, control periods and readings
# searched on the rigid engine (random points, Nelder-Mead, CMA-ES on the
# credibility-first objective, the search's power test), the shortlist
# assessed on ODE, the chosen point by the declared order, out-of-sample
# fits, the mass sensitivity, P2's trade-off and the compatibility map; under
# the mass reading M1 (arm.mass_scale = 0.3) into $(OUT)/fidelity/, then M2
# (0.7, "reduced by 30 %") into $(OUT)/fidelity-m07/. M1's chosen point is
# presets/paper-calibrated.toml (docs/fidelity.md).
FIDELITY_FLAGS ?= --seed 1
fidelity: release
	./target/release/reach fidelity $(FIDELITY_FLAGS) --out $(OUT)/fidelity
	./target/release/reach fidelity $(FIDELITY_FLAGS) --set arm.mass_scale=0.7 --out $(OUT)/fidelity-m07

# Cross-validation: ODE against the pure-Rust engine (semi-implicit Euler) on
# the paper preset, PD and tacit; fails when a difference exceeds its tolerance.
xval: release
	./target/release/reach xval --controller both

# Every sweeps/*.toml into $(OUT)/sweeps/<name>; SWEEP_FLAGS="--resume" keeps completed runs.
SWEEPS := $(wildcard sweeps/*.toml)
SWEEP_FLAGS ?=
CALIBRATE_FLAGS ?= --budget 1500 --seed 1 --engine rigid --confirm ode

sweep: release
	@set -e; for spec in $(SWEEPS); do \
	  name=$$(basename $$spec .toml); \
	  echo "make sweep: $$spec -> $(OUT)/sweeps/$$name"; \
	  ./target/release/reach sweep $$spec --out $(OUT)/sweeps/$$name $(SWEEP_FLAGS); \
	done

# The calibration: the search on the rigid engine, every reported point
# confirmed on ODE (a few seconds on 2 cores), then each written point
# assessed as `reach assess` does (about 30 s on 2 cores under load;
# --no-assess in CALIBRATE_FLAGS skips it). presets/table1-fit.toml was
# found by the same search on ODE (about 80 s for the search):
#   make calibrate CALIBRATE_FLAGS="--budget 1500 --seed 1 --engine ode"
calibrate: release
	./target/release/reach calibrate $(CALIBRATE_FLAGS) --out $(OUT)/calibrate

# Benchmarks (criterion) and their ratios; then whole-process timings and peak
# memory with GNU time (Debian package `time`, installed when missing).
bench: release
	@command -v /usr/bin/time >/dev/null || { echo "make bench: installing time"; \
	  $(SUDO) apt-get install -y -qq time; }
	$(RELEASE_CARGO) bench --bench paper_run --bench sweep
	$(RELEASE_CARGO) run --release -q --example bench_report
	@mkdir -p $(OUT)/bench
	@echo "reach replicate as a whole process (both controllers, figures and the assessment):"
	@/usr/bin/time -f "  %e s wall, %M KB peak resident" \
	  ./target/release/reach replicate --out $(OUT)/bench/replicate > /dev/null
	@echo "make calibrate's search (budget 1500, seed 1, rigid engine, confirmed on ODE, without the assessment; target < 60 s):"
	@/usr/bin/time -f "  %e s wall, %M KB peak resident" \
	  ./target/release/reach calibrate $(filter-out --no-assess,$(CALIBRATE_FLAGS)) --no-assess --quiet --out $(OUT)/bench/calibrate > /dev/null
	@echo "a 1-hour simulated run writing its CSV (target: peak resident < 50 MB):"
	@/usr/bin/time -f "  %e s wall, %M KB peak resident" \
	  ./target/release/reach run --duration 3600 --out $(OUT)/bench/hour.csv > /dev/null
	@rm -f $(OUT)/bench/hour.csv
	@echo "reach optimal with its defaults (the exact optimum, 12 tolerances, 3 controllers, the ODE replay; target < 60 s on 2 cores):"
	@/usr/bin/time -f "  %e s wall, %M KB peak resident" \
	  ./target/release/reach optimal --out $(OUT)/bench/optimal > /dev/null

# The release build for this machine's TARGET_CPU against a portable one: the
# same bytes from runs on both engines, a calibration, a sweep and a small
# fidelity study (scripts/simd-check.sh; about 5 minutes, the portable build
# in target/portable).
simd-check: deps
	bash scripts/simd-check.sh "$(TARGET_CPU)" $(OUT)/simd-check

fmt:
	$(CARGO) fmt --all

# Memory safety: the ODE wrapper's tests and a short `reach run` under
# valgrind memcheck; fails on any error or definite leak.
valgrind: deps
	@command -v valgrind >/dev/null || { $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends valgrind; }
	scripts/valgrind.sh

# Coverage-guided fuzzing (cargo fuzz) of the configuration parser, the arm
# builder and the ODE wrapper, FUZZ_SECONDS per target. libFuzzer needs g++.
FUZZ_SECONDS ?= 60
fuzz: deps
	@command -v g++ >/dev/null || { $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends g++; }
	FUZZ_SECONDS=$(FUZZ_SECONDS) scripts/fuzz.sh

clean:
	$(CARGO) clean
	rm -rf $(OUT)
