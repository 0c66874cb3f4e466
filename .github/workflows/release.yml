# Release build of the shippable FMUs for several platforms, for a hosted CI (GitHub Actions).
#
# It CANNOT RUN HERE: the development machines and CI of this project reach only the package
# registries, have no Windows or macOS runner, and Rust's standard library for those targets
# cannot be installed. It is written to be run on a hosted CI; what it runs locally is tested
# (scripts/package, `prrr package --binary`, tests/python/test_platforms.py with zig-built foreign
# libraries).
#
# One job per platform builds the library (Linux through scripts/package: zig-linked, glibc 2.17
# floor, stripped), and a merge job on Linux packages every library into each FMU with
# `prrr package --binary PLATFORM=PATH`, which checks each library's format, architecture and FMI
# exports, then validates the merged FMUs with fmpy.
name: release

on:
  push:
    tags: ["v*"]
  workflow_dispatch:

jobs:
  linux:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
      - name: setup (libclang-dev, binutils, .venv with ziglang + cargo-zigbuild)
        run: sudo scripts/setup && sudo chown -R "$USER" .venv
      - name: scripts/package (x86_64-unknown-linux-gnu.2.17, stripped)
        run: scripts/package
      - uses: actions/upload-artifact@v4
        with:
          name: x86_64-linux
          path: |
            target/ship/prrr
            target/ship/libprrr_*.so
            target/ship/libprrr_*.so.debug

  windows:
    runs-on: windows-latest
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
      - name: LLVM for bindgen (fmi-sys)
        run: choco install llvm -y
      - name: cargo build --release (the FMU libraries, one per model)
        shell: bash
        run: |
          export RUSTFLAGS="--remap-path-prefix=$(pwd -W)=/prrr --remap-path-prefix=$USERPROFILE/.cargo=/cargo"
          cargo build --release --locked -p prrr-fmu-manipulator -p prrr-fmu-drive
      - uses: actions/upload-artifact@v4
        with:
          name: x86_64-windows
          path: target/release/prrr_*.dll

  macos:
    runs-on: macos-14 # Apple silicon
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
      - name: cargo build --release (the FMU libraries, one per model)
        run: |
          export RUSTFLAGS="--remap-path-prefix=$(pwd)=/prrr --remap-path-prefix=$HOME/.cargo=/cargo"
          cargo build --release --locked -p prrr-fmu-manipulator -p prrr-fmu-drive
          strip -x target/release/libprrr_*.dylib
      - uses: actions/upload-artifact@v4
        with:
          name: aarch64-darwin
          path: target/release/libprrr_*.dylib

  merge:
    needs: [linux, windows, macos]
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/download-artifact@v4
        with:
          path: built
      - name: set up Python (fmpy for validation)
        run: sudo scripts/setup && sudo chown -R "$USER" .venv
      - name: prrr package --binary ... (every platform folder in every FMU)
        run: |
          chmod +x built/x86_64-linux/prrr
          args=()
          for f in built/x86_64-windows/*.dll; do args+=(--binary "x86_64-windows=$f"); done
          for f in built/aarch64-darwin/*.dylib; do args+=(--binary "aarch64-darwin=$f"); done
          built/x86_64-linux/prrr package --out-dir fmus \
            --library-dir built/x86_64-linux "${args[@]}"
      - name: validate (fmpy)
        run: |
          .venv/bin/python -c '
          import glob, sys
          from fmpy.validation import validate_fmu
          bad = {f: validate_fmu(f) for f in glob.glob("fmus/*.fmu")}
          bad = {f: p for f, p in bad.items() if p}
          print(bad or "all FMUs valid"); sys.exit(1 if bad else 0)'
      - uses: actions/upload-artifact@v4
        with:
          name: fmus
          path: fmus/*.fmu
