# Shared by the tests that run Python clients: the gazecast package (R35, "Client
# libraries") pip-installed into a fresh virtual environment, as its README says. Source it.
#
# gazecast_python_env DIR: makes DIR a new venv over Debian's /usr/bin/python3 (whose
# python3-grpcio and python3-protobuf it sees: --system-site-packages), installs
# client_examples/python into it offline (--no-build-isolation: Debian's setuptools builds
# it; --no-index: nothing is fetched) and sets GAZECAST_PYTHON to its interpreter.
gazecast_python_env() {
  local dir=$1 root
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
  rm -rf "$dir"
  /usr/bin/python3 -m venv --system-site-packages "$dir"
  # pip builds in the package's directory: built from a copy (with ../../proto beside it, as
  # in the source tree), tests running at once never share that build, and the tree stays
  # clean.
  mkdir -p "$dir/source"
  tar -C "$root" --exclude=build --exclude='*.egg-info' --exclude=__pycache__ \
    --exclude='*_pb2*.py' -cf - client_examples/python proto | tar -C "$dir/source" -xf -
  "$dir/bin/python" -m pip install --quiet --no-build-isolation --no-index \
    "$dir/source/client_examples/python"
  GAZECAST_PYTHON=$dir/bin/python
}
