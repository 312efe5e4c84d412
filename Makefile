# The two README commands: `make demo` and `make test`. Everything else is setup they call.
# Setup is idempotent: each step checks first and does nothing when already done.
VENV   := .venv
PY     := $(VENV)/bin/python
FXC    := $(VENV)/bin/fxc
APT_PKGS := python3-venv libegl1 libgl1 libgl1-mesa-dri glslang-tools glslang-dev g++ spirv-tools spirv-cross cmake ninja-build meson
STAMP  := $(VENV)/.installed

.PHONY: demo test fuzz setup apt venv naga glslanglib nativeclient bench clean

setup: apt venv naga glslanglib nativeclient

apt:
	@missing=""; for p in $(APT_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "setup: installing apt packages:$$missing"; \
	  SUDO=""; [ "$$(id -u)" = 0 ] || SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing >/dev/null; \
	fi

$(STAMP): pyproject.toml
	@test -x $(PY) || python3 -m venv $(VENV)
	@echo "setup: installing fxc (editable) into $(VENV)"
	@$(PY) -m pip install -q --upgrade pip >/dev/null
	@$(PY) -m pip install -q -e '.[dev]'
	@touch $(STAMP)

venv: $(STAMP)

# glslang in process (fxc/back/tools/glslang_lib.py): one shared library linked from the PIC
# static archives of glslang-dev (glslang's C API) and spirv-tools (validator, disassembler),
# so SPIR-V needs no glslangValidator process per pass. Built into the venv (ignored by git),
# and again only when missing or older than an archive it comes from (an apt upgrade) or the
# shim or the export list. Debian's libshaderc.so.1 cannot stand in: it does not load
# (undefined glslang symbols).
GLSLANG_LIB := $(VENV)/lib/fxc/libfxcglslang.so
# Linked whole: the archives of the C APIs that only ctypes calls (glslang's glslang_* and its
# default resource limits). The rest, libSPIRV.a included, only for the objects something
# uses: libSPIRV.a whole also linked glslang's own disassembler tables (doc.cpp: 65,536
# InstructionParameters built at load, 7.4 MB of bss), ~4.5 ms of every dlopen, for a
# disassembler fxc never calls (SPIRV-Tools' spvBinaryToText prints its disassembly).
# libSPIRV.a's C API (glslang_program_SPIRV_*) is one object, pulled by naming one of its
# functions (GLSLANG_SPIRV_API).
GLSLANG_WHOLE := libglslang.a libglslang-default-resource-limits.a
GLSLANG_REST := libSPIRV.a libMachineIndependent.a libGenericCodeGen.a libOSDependent.a \
  libOGLCompiler.a
GLSLANG_SPIRV_API := glslang_program_SPIRV_generate_with_options
SPVTOOLS_LIBS := libSPIRV-Tools-opt.a libSPIRV-Tools.a
# ... and one function of ours beside the C API (parse a shader in one call, as glslangValidator)
GLSLANG_SHIM := fxc/back/tools/glslang_shim.cpp
# What the library exports (a version script: the C APIs; all else is bound at link time).
# The library is linked again when any of its inputs, or this Makefile (its link line), is newer.
GLSLANG_EXPORTS := fxc/back/tools/glslang_exports.map
glslanglib: apt venv
	@g=$$(dpkg -L glslang-dev 2>/dev/null | grep '/libglslang\.a$$' | head -n1); \
	s=$$(dpkg -L spirv-tools 2>/dev/null | grep '/libSPIRV-Tools\.a$$' | head -n1); \
	if [ -z "$$g" ] || [ -z "$$s" ]; then \
	  echo "setup: warning: glslang-dev or spirv-tools archives not found: SPIR-V runs glslangValidator processes"; exit 0; fi; \
	G=$$(dirname "$$g"); S=$$(dirname "$$s"); out=$(GLSLANG_LIB); stale=""; [ -f "$$out" ] || stale=1; \
	whole=""; rest=""; \
	for a in $(GLSLANG_WHOLE); do whole="$$whole $$G/$$a"; done; \
	for a in $(GLSLANG_REST); do rest="$$rest $$G/$$a"; done; \
	for a in $(SPVTOOLS_LIBS); do rest="$$rest $$S/$$a"; done; \
	for a in $$whole $$rest $(GLSLANG_SHIM) $(GLSLANG_EXPORTS) Makefile; do [ "$$a" -nt "$$out" ] && stale=1; done; \
	if [ -n "$$stale" ]; then \
	  echo "setup: linking $$out (glslang in process)"; mkdir -p "$$(dirname "$$out")"; \
	  g++ -shared -s -O2 -fPIC -Wl,-z,defs -Wl,--version-script=$(GLSLANG_EXPORTS) \
	    -Wl,--undefined=$(GLSLANG_SPIRV_API) -o "$$out.tmp" $(GLSLANG_SHIM) \
	    -Wl,--whole-archive $$whole -Wl,--no-whole-archive \
	    -Wl,--start-group $$rest -Wl,--end-group -lpthread && mv -f "$$out.tmp" "$$out"; \
	fi

# The native client (fxc/cli/native_client/, built by fxc/cli/native.py): .venv/bin/fxc hands a
# compile to a warm `fxc server` without starting Python (~20 ms CPU less per compile) and
# runs pip's console script, kept at .venv/lib/fxc/client/fxc, for everything else. Built
# again when .venv/bin/fxc is not one (pip rewrote it) or is older than what it is made from
# (its sources, the interpreter, site-packages: the import path it embeds), or when it says
# the interpreter's stat is not the one it was built with (an upgrade in place installs the
# interpreter with its package's older mtime). Without a C compiler the step warns and
# .venv/bin/fxc stays pip's script. The import path is the build's: after editing a .pth file
# in place (site-packages' mtime stays), run `make setup` again. Its sources are every file of
# fxc/cli/native_client/, and the folder itself (a file added or removed changes its mtime).
NATIVE_INPUTS := fxc/cli/native_client $(wildcard fxc/cli/native_client/*) fxc/cli/native.py \
  fxc/cli/handover.py fxc/cli/__init__.py fxc/codecache.py
nativeclient: venv
	@out=$(FXC); stale=""; \
	[ "$$(head -c 4 "$$out" 2>/dev/null | od -An -c | tr -d ' ')" = "177ELF" ] || stale=1; \
	[ -f $(VENV)/lib/fxc/client/fxc ] || stale=1; \
	for f in $(NATIVE_INPUTS) $(PY) $(STAMP) $(VENV)/lib/python*/site-packages; do \
	  [ "$$f" -nt "$$out" ] && stale=1; done; \
	[ -z "$$stale" ] && env -i LC_ALL=C.UTF-8 "$$out" --native-client-key 2>/dev/null \
	  | grep -q '^fallback: the interpreter changed' && stale=1; \
	if [ -n "$$stale" ]; then \
	  echo "setup: building $$out (the native client of fxc server)"; \
	  $(PY) -m fxc.cli.native build $(VENV) \
	    || echo "setup: warning: no native client: $$out stays the Python script (each served compile starts Python)"; \
	fi

# naga (WGSL) comes from cargo. Without a Rust toolchain the step warns instead of failing
# `make demo`/`make test`: only the WGSL back end needs naga, and its tests skip (MSL is
# spirv-cross's, an apt package).
naga:
	@export PATH="$$HOME/.cargo/bin:$$PATH"; \
	if ! command -v naga >/dev/null 2>&1; then \
	  if command -v cargo >/dev/null 2>&1; then \
	    echo "setup: cargo install naga-cli"; \
	    cargo install naga-cli --locked -q || echo "setup: warning: cargo install naga-cli failed: WGSL target unavailable"; \
	  else \
	    echo "setup: warning: no cargo (Rust) found: naga not installed, WGSL target unavailable (install Rust, then 'make naga')"; \
	  fi; \
	fi

demo: setup
	@PATH="$$HOME/.cargo/bin:$$PATH" $(FXC) demo samples -o out

test: setup
	@PATH="$$HOME/.cargo/bin:$$PATH" $(PY) -m pytest -n 2 tests

# The fuzzer, long (minutes): every input kind, every target (the external back ends too), and
# the hostile-input memory checks at full size. `make test` runs the same properties briefly.
FUZZ_EXAMPLES ?= 3000
fuzz: setup
	@PATH="$$HOME/.cargo/bin:$$PATH" FXC_FUZZ_LONG=1 FXC_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) \
	  $(PY) -m pytest -q -s tests/fuzz tests/test_hostile.py

bench: setup
	@PATH="$$HOME/.cargo/bin:$$PATH" $(PY) benches/run.py

clean:
	rm -rf out .fxc-cache
