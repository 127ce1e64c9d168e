#!/usr/bin/env bash
# The README's test command: the Rust suite, then the Python package built as a wheel,
# installed into a fresh venv and tested with pytest (python/tests/). Fails, never
# passes empty: pytest exits 5 when it collects no test, and `set -e` passes that on.
set -euo pipefail
cd "$(dirname "$0")/.."

# wgpu's Vulkan probe makes libwayland print a harmless "error: XDG_RUNTIME_DIR is
# invalid or not set" per adapter enumeration where no runtime directory is set
# (src/gpu/headless.rs). `ptkit` sets a private one in main; the test binaries, which
# create GPU contexts on many threads, get one here, before they start.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  XDG_RUNTIME_DIR="$(mktemp -d)"
  export XDG_RUNTIME_DIR
fi

# Dawn's node binding (npm `webgpu`, pinned by dawn/package-lock.json), which the
# Dawn runtime's tests run on (tests/suite/gpu_dawn.rs), and its executor's own test.
# Without npm those tests skip loudly; PTKIT_REQUIRE_DAWN=1 (CI) makes that a failure.
if command -v npm >/dev/null 2>&1; then
  npm ci --prefix dawn --no-audit --no-fund --loglevel=error
  NODEVICE_SELECT=1 node dawn/selftest.mjs | tail -n 1
elif [ "${PTKIT_REQUIRE_DAWN:-}" = 1 ]; then
  echo "PTKIT_REQUIRE_DAWN=1 but npm is missing (install Node.js 20 with npm)" >&2
  exit 1
fi

cargo test --workspace

# The wheel, in the dev profile: it reuses what `cargo test` just compiled (the same
# workspace, lock file and build folder), where a release build would compile wgpu and
# the rest again. `pip install ./python` is the users' (release) build of the same crate.
VENV="${PTKIT_VENV:-$PWD/target/py-venv}"
PYTHON="${PYTHON:-python3}"
[ -x "$VENV/bin/python" ] || "$PYTHON" -m venv "$VENV"
"$VENV/bin/python" -m pip install -q --disable-pip-version-check \
  'maturin>=1.16,<2' 'numpy>=1.21' pytest meshio 'vtk>=9.7,<9.8'
rm -rf target/wheels-dev
start=$(date +%s)
"$VENV/bin/maturin" build --profile dev -m python/Cargo.toml --out target/wheels-dev
echo "wheel built in $(( $(date +%s) - start )) s"
"$VENV/bin/python" -m pip install -q --disable-pip-version-check --force-reinstall --no-deps target/wheels-dev/*.whl

# VTK renders offscreen through Mesa's EGL (libegl1 libegl-mesa0 libgl1-mesa-dri).
export VTK_DEFAULT_OPENGL_WINDOW="${VTK_DEFAULT_OPENGL_WINDOW:-vtkEGLRenderWindow}"
# Run from the tests folder against the installed wheel, not the source tree.
cd python/tests
"$VENV/bin/python" -m pytest -q -rs --durations=5 .
