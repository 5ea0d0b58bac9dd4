# YAMIDAMA: two commands.
#   make play   build (release) and play the game; without a display, renders the demo to out/play.png
#   make test   fmt + clippy + the whole test suite, on lavapipe unless GPU=1
#   make fuzz   libFuzzer on every parser of untrusted input, FUZZ_SECONDS (60) each
# Both first install the Debian/Ubuntu packages they need, only those missing.

SHELL := /bin/bash
CARGO ?= cargo
# Shared by debug, release and CI builds: shaderc (built from source, ~9 min on 2 cores) is
# compiled once and its static library kept here.
SHADERC_LIB_DIR ?= $(HOME)/.cache/yamidama/shaderc
export SHADERC_LIB_DIR
# The oldest Rust the locked dependencies build with (the highest rust-version in Cargo.lock's
# packages; Cargo.toml's rust-version says the same).
RUST_MIN := 1.90
# lavapipe's ICD file, looked up by the shell when the tests start: deps-test may only just have
# installed mesa-vulkan-drivers, so it must not be resolved when this Makefile is parsed.
LVP_ICD = $$(ls /usr/share/vulkan/icd.d/lvp_icd.*.json 2>/dev/null | head -n1)

BUILD_PACKAGES := cmake ninja-build python3 git g++ make pkg-config libasound2-dev libudev-dev
RUNTIME_PACKAGES := libvulkan1 mesa-vulkan-drivers libasound2 libudev1 libx11-6 libx11-xcb1 libxcursor1 libxrandr2 libxi6 \
	libxkbcommon0 libxkbcommon-x11-0
TEST_PACKAGES := vulkan-validationlayers xvfb xauth

.PHONY: lua-seed play test fuzz build lint bake soak docs-images gallery deps-play deps-test deps-node apt-node shaderc-cache shaderc-note clean-shaderc gltf-validator

# The official glTF validator (an npm package), for the tests that check the baked content and
# the loader against it; `make test` installs nodejs and npm from apt where npm is missing.
GLTF_VALIDATOR_DIR ?= $(HOME)/.cache/yamidama/node

play: deps-play lua-seed
	@$(MAKE) --no-print-directory shaderc-note SHADERC_PROFILE=--release
	$(CARGO) build --release
	@$(MAKE) --no-print-directory shaderc-cache
	"$${CARGO_TARGET_DIR:-target}/release/yamidama" play $(ARGS)

build: deps-play lua-seed
	@$(MAKE) --no-print-directory shaderc-note
	$(CARGO) build
	@$(MAKE) --no-print-directory shaderc-cache

# Tests pin lavapipe (VK_DRIVER_FILES) so Mesa's hardware drivers are not probed and results
# are the same everywhere; `make test GPU=1` uses the machine's real devices instead.
test: deps-test gltf-validator lua-seed
	$(CARGO) fmt --check
	@$(MAKE) --no-print-directory shaderc-note
	$(CARGO) build --all-targets
	@$(MAKE) --no-print-directory shaderc-cache
	$(CARGO) clippy --all-targets -- -D warnings
	$(CARGO) clippy --lib --features profile -- -D warnings
	@$(if $(GPU),,icd=$(LVP_ICD); [ -n "$$icd" ] || { echo "lavapipe's ICD file is missing from /usr/share/vulkan/icd.d (mesa-vulkan-drivers)"; exit 1; })
	$(if $(GPU),,VK_DRIVER_FILES=$(LVP_ICD)) YAMIDAMA_REQUIRE_VALIDATION=1 YAMIDAMA_REQUIRE_GLTF_VALIDATOR=1 NODE_PATH=$(GLTF_VALIDATOR_DIR)/node_modules \
		xvfb-run -a -s "-screen 0 1280x1024x24" $(CARGO) test -- $(TEST_ARGS)

# Each parser of untrusted input under libFuzzer (fuzz/, tools/fuzz.sh; docs/robustness.md,
# "Fuzzing") for FUZZ_SECONDS each; FUZZ_TARGETS picks some of
# gltf scene replay settings set_pairs wav. Not part of `make test`, which only replays the
# seed corpus and the recorded crashes (tests/fuzz_regressions.rs).
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?= gltf scene replay settings set_pairs wav
fuzz: deps-play
	@$(MAKE) --no-print-directory shaderc-note
	CARGO="$(CARGO)" FUZZ_SECONDS=$(FUZZ_SECONDS) tools/fuzz.sh $(FUZZ_TARGETS)

# The vendored Lua's fixed string-hash seed is a C flag in .cargo/config.toml (HOST_CFLAGS), and
# cargo does not rebuild the Lua library when such a flag changes: when the flag differs from
# the one the target folder's Lua was built with (or that is unknown), mlua-sys is rebuilt
# (about half a minute). The game checks the seed at start too (docs/modding.md).
lua-seed:
	@dir="$${CARGO_TARGET_DIR:-target}"; stamp="$$dir/.lua-seed-flag"; \
	flag="$$(grep -m1 '^HOST_CFLAGS' .cargo/config.toml)"; \
	if [ "$$(cat "$$stamp" 2>/dev/null)" != "$$flag" ]; then \
		echo "rebuilding the vendored Lua for its hash seed ($$flag)"; \
		$(CARGO) clean -p mlua-sys && mkdir -p "$$dir" && printf '%s\n' "$$flag" > "$$stamp"; \
	fi

# Re-make the game's content (assets/models, assets/scenes/fortress.toml) from src/content.
bake: build
	"$${CARGO_TARGET_DIR:-target}/debug/yamidama" bake

gltf-validator: deps-node
	@if [ ! -d "$(GLTF_VALIDATOR_DIR)/node_modules/gltf-validator" ]; then \
		echo "installing gltf-validator into $(GLTF_VALIDATOR_DIR)"; \
		npm install --silent --no-audit --no-fund --prefix "$(GLTF_VALIDATOR_DIR)" gltf-validator@2.0.0-dev.3.10; \
	fi

# nodejs and npm from apt, only where no npm is on the PATH (a nodejs from elsewhere brings its own).
deps-node:
	@command -v npm >/dev/null || $(MAKE) --no-print-directory apt-node

apt-node:
	$(call apt_install,nodejs npm)

lint:
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets -- -D warnings

# The README's pictures, rendered by the project itself.
docs-images: build
	@echo "docs-images: 36 renders and replays into docs/images, each saying what it wrote as it finishes (minutes on lavapipe)"
	bin="$${CARGO_TARGET_DIR:-target}/debug/yamidama"; \
	$$bin render --size 1280x720 --out docs/images/demo.png && \
	for v in albedo normal position roughness metallic depth emission lit_no_post; do \
		$$bin render --scene assets/scenes/fortress.toml --size 320x180 --view $$v --set camera=0,2.2,-3,1.5,2.6,-30 \
			--out docs/images/view-$$v.png || exit 1; done && \
	$$bin render --scene assets/scenes/fortress.toml --size 960x540 --out docs/images/fortress-courtyard.png && \
	$$bin render --scene assets/scenes/fortress.toml --size 960x540 --set camera=0,2.2,-3,1.5,2.6,-30 --out docs/images/fortress-hall.png && \
	$$bin render --scene assets/scenes/showcase.toml --size 960x540 --set anim=idle --set anim_time=0.5 --out docs/images/figures.png && \
	$$bin render --scene assets/scenes/fortress.toml --size 640x360 --set lights=1024 --view lights --set camera=0,2.2,-3,1.5,2.6,-30 --out docs/images/view-lights.png && \
	$$bin render --scene assets/scenes/fortress.toml --size 480x270 --set lights=1024 --set camera=0,2.2,-3,1.5,2.6,-30 --out docs/images/hall-1024-lights.png && \
	for t in aces neutral; do $$bin render --scene assets/scenes/fortress.toml --size 480x270 --set tonemap=$$t \
		--set camera=0,2.2,-3,1.5,2.6,-30 --out docs/images/tonemap-$$t.png || exit 1; done && \
	$$bin render --size 320x180 --set effects=sky --out out/noaa.png && \
	$$bin render --size 320x180 --set effects=sky,fxaa --set fxaa=high --out out/aa.png && \
	python3 tools/crop-compare.py out/noaa.png out/aa.png docs/images/fxaa-before-after.png 100 60 80 50 4 && \
	for v in shadow shadow_map; do $$bin render --scene assets/scenes/fortress.toml --size 320x180 --view $$v \
		--out docs/images/view-$$v.png || exit 1; done && \
	for f in hard pcf5 vsm; do $$bin render --scene assets/scenes/showcase.toml --size 480x270 --set anim=idle \
		--set anim_time=0.5 --set effects=sky,shadows --set shadow_filter=$$f --out out/shadow-$$f.png || exit 1; done && \
	python3 tools/crop-compare.py out/shadow-hard.png out/shadow-pcf5.png out/shadow-vsm.png \
		docs/images/shadows-hard-pcf-vsm.png 150 150 100 70 3 && \
	for m in prefiltered mip; do $$bin render --size 480x270 --set effects=sky,ibl --set ibl=$$m \
		--set camera=0,1.6,7.5,0,0.6,-1 --out docs/images/ibl-$$m.png || exit 1; done && \
	$$bin render --scene assets/scenes/moonlit_floor.toml --size 960x540 --set anim=idle --set anim_time=0.5 \
		--out docs/images/moonlit-floor.png && \
	$$bin render --scene assets/scenes/fortress.toml --size 640x360 --set camera=0,2,12,0,2.5,-5 --out docs/images/bloom.png && \
	$$bin replay assets/replays/victory.replay --screenshot-at 20 --size 960x540 --out docs/images/game-hall.png && \
	$$bin replay assets/replays/victory.replay --screenshot-at 130 --size 960x540 --out docs/images/game-boss.png && \
	$$bin replay assets/replays/victory.replay --screenshot-at 207 --size 960x540 --out docs/images/game-victory.png && \
	$$bin replay assets/replays/victory.replay --screenshot-at 62 --out docs/images/mini-boss.png && \
	$$bin replay assets/replays/victory.replay --screenshot-at 112 --out docs/images/lock-on.png && \
	$$bin replay assets/replays/victory.replay --screenshot-at 1 --overlay title --size 960x540 --out docs/images/game-title.png && \
	$$bin replay assets/replays/victory.replay --screenshot-at 1 --overlay settings --size 960x540 --out docs/images/game-settings.png && \
	$$bin replay assets/replays/trial_turns.replay --screenshot-at 5 --overlay debug --size 1280x720 --out docs/images/debug-overlay-turns.png && \
	$$bin replay assets/replays/trial_pillar.replay --screenshot-at 0.45 --overlay debug --size 1280x720 --out docs/images/debug-overlay-pillar.png

# The soak (docs/perf.md): the game in a window under Xvfb for MINUTES (default 60), replays
# on a loop through the menus and resizes, memory sampled; out/soak/soak.{tsv,png,md}.
soak: deps-test
	@$(MAKE) --no-print-directory shaderc-note SHADERC_PROFILE=--release
	$(CARGO) build --release
	@$(MAKE) --no-print-directory shaderc-cache
	YAMIDAMA_BIN="$${CARGO_TARGET_DIR:-target}/release/yamidama" tools/soak.sh $(or $(MINUTES),60)

# docs/gallery.md: every sample model of ../shared/assets-ref rendered by the project.
gallery: build
	tools/gallery.sh "$${CARGO_TARGET_DIR:-target}/debug/yamidama"

# Installs, with apt-get, the packages of $(1) that are not installed yet.
define apt_install
	@missing=""; for p in $(1); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
		echo "installing:$$missing"; \
		if [ "$$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi; \
		$$SUDO apt-get update -q && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -q --no-install-recommends $$missing; \
	fi
	@command -v $(CARGO) >/dev/null || { echo "cargo not found: install Rust $(RUST_MIN) or newer (https://rustup.rs)"; exit 1; }
	@have=$$(rustc --version | sed -E 's/^rustc ([0-9]+\.[0-9]+).*/\1/'); \
	if [ "$$(printf '%s\n%s\n' "$(RUST_MIN)" "$$have" | sort -V | head -n1)" != "$(RUST_MIN)" ]; then \
		echo "Rust $$have is too old: the locked dependencies need Rust $(RUST_MIN) or newer (rustup update)"; exit 1; \
	fi
	@mkdir -p "$(SHADERC_LIB_DIR)"
endef

deps-play:
	$(call apt_install,$(BUILD_PACKAGES) $(RUNTIME_PACKAGES))

deps-test:
	$(call apt_install,$(BUILD_PACKAGES) $(RUNTIME_PACKAGES) $(TEST_PACKAGES))

# After the first build, keep shaderc's static library so no later build compiles it again.
shaderc-cache:
	@if [ ! -f "$(SHADERC_LIB_DIR)/libshaderc_combined.a" ]; then \
		lib=$$(find "$${CARGO_TARGET_DIR:-target}" -path '*shaderc-sys-*' -name libshaderc_combined.a 2>/dev/null | head -n1); \
		if [ -n "$$lib" ]; then mkdir -p "$(SHADERC_LIB_DIR)" && cp "$$lib" "$(SHADERC_LIB_DIR)/" && echo "cached shaderc in $(SHADERC_LIB_DIR)"; fi; \
	fi

# Before a build. A library a build left in the target folder but not cached yet is cached
# first (a build of another profile then links it instead of compiling it again). With none
# anywhere, cargo compiles shaderc from source and shows nothing but "shaderc-sys(build)" for
# minutes (nothing at all where its output is not a terminal, as in CI): say so, once. It is
# compiled here, alone, and cached before the real build: build.rs and the game (hot reload)
# both link it, as a build dependency and a normal one, which cargo may build as two units with
# a build script run each (when their profiles differ, as the release profile's build-override
# does), so a build that found no library could compile it twice. Measured on 2 cores: this
# step 8 min 55 s, then the debug build links the cached library. SHADERC_PROFILE: the build's
# profile flag (--release or none).
shaderc-note: shaderc-cache
	@if [ ! -f "$(SHADERC_LIB_DIR)/libshaderc_combined.a" ]; then \
		echo "shaderc (the GLSL compiler, C++) is not cached yet: cargo compiles it from source now, once, about 9 minutes on 2 cores ($$(nproc) here) with no output of its own; the library is then kept in $(SHADERC_LIB_DIR) for every later build"; \
		$(CARGO) build $(SHADERC_PROFILE) -p shaderc-sys && $(MAKE) --no-print-directory shaderc-cache; \
	fi

clean-shaderc:
	rm -rf "$(SHADERC_LIB_DIR)"
