# Build, test and reproduce the replication. `make replicate` and `make test`
# are the two commands a fresh Debian machine needs; both install what is
# missing first (`make deps`).

CARGO ?= cargo
OUT ?= results
# Debian packages the build needs: libode (the physics engine, with its
# pkg-config file), libclang (for bindgen), pkg-config, a C compiler.
DEB_PACKAGES := libode-dev libclang-dev pkg-config gcc

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all deps build release test replicate fmt clippy doc clean valgrind fuzz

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
	$(CARGO) build --release --bin reach

test: deps
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	$(CARGO) test --workspace
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps

replicate: release
	./target/release/reach replicate --out $(OUT)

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
