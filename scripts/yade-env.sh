# Sourced by scripts/yade and scripts/yade-batch (not a command): the YADE that
# scripts/bootstrap built for this checkout, in $yade_exe (add -batch for the batch runner),
# with the checkout's plugin and Python installed next to it; $here is the checkout.
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
launcher=scripts/$(basename "$0")
# GEOGRID_BUILD: the build directory of the checkout to use (default build; build-mpi: the
# YADE with MPI that `scripts/bootstrap --mpi` makes)
build_dir="$here/${GEOGRID_BUILD:-build}"
env_file="$build_dir/yade.env"
if [ ! -f "$env_file" ]; then
  echo "$launcher: yade-geogrid is not set up in this checkout ($env_file is missing)." >&2
  echo "Run scripts/bootstrap first: it builds YADE once (about 11-19 min here) and then the plugin." >&2
  exit 1
fi
# shellcheck disable=SC1090
. "$env_file"
yade_exe="$YADE_PREFIX/bin/yade-$YADE_VERSION"
if [ ! -x "$yade_exe" ]; then
  echo "$launcher: $yade_exe not found; the YADE cache was removed. Run scripts/bootstrap again." >&2
  exit 1
fi
# pyenv's Python has none of YADE's modules: keep it off the path
export PATH="$YADE_PREFIX/bin:$(printf '%s' "$PATH" | tr ':' '\n' | grep -v '\.pyenv' | paste -sd: -)"
export GEOGRID_SOURCE_DIR="$here"
# YADE puts its own library directory first on sys.path: keep the copy installed there in
# step with this checkout (copies only what changed; C++ changes need scripts/bootstrap).
cmake --install "$build_dir" >/dev/null
