"""The build hook of the gazecast package: generates its stubs (gazecast.v1.types_pb2,
service_pb2, service_pb2_grpc) at build time with protoc and Debian's grpc_python_plugin,
from the project's proto/ (../../proto from here; GAZECAST_PROTO_DIR names another). The
rest of the package is in pyproject.toml."""
import os
import shutil
import subprocess
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
PROTOS = ("gazecast/v1/types.proto", "gazecast/v1/service.proto")
WITH_SERVICE = ("gazecast/v1/service.proto",)  # the ones with a gRPC service


def tool(variable, name, debian_package):
    """A program: where `variable` says, else on PATH; a clear stop when it is neither."""
    given = os.environ.get(variable)
    if given:
        if not os.access(given, os.X_OK):
            raise SystemExit(f"gazecast: cannot generate the stubs: {variable}={given} is not "
                             f"a program")
        return given
    path = shutil.which(name)
    if not path:
        raise SystemExit(f"gazecast: cannot generate the stubs: {name} not found (install "
                         f"Debian's {debian_package}, as scripts/setup.sh does, or set "
                         f"{variable} to the program)")
    return path


class BuildPyWithStubs(build_py):
    """build_py, then the generated stubs into the build (into src/ for an editable
    install, which imports from there)."""

    def run(self):
        super().run()
        out = HERE / "src" if getattr(self, "editable_mode", False) else Path(self.build_lib)
        generate_stubs(out)


def generate_stubs(out):
    proto_dir = Path(os.environ.get("GAZECAST_PROTO_DIR") or HERE / ".." / ".." / "proto").resolve()
    missing = [p for p in PROTOS if not (proto_dir / p).is_file()]
    if missing:
        raise SystemExit(f"gazecast: cannot generate the stubs: {', '.join(missing)} not in "
                         f"{proto_dir} (build from the project's source tree, or set "
                         f"GAZECAST_PROTO_DIR to its proto/ directory)")
    protoc = tool("PROTOC", "protoc", "protobuf-compiler")
    plugin = tool("GRPC_PYTHON_PLUGIN", "grpc_python_plugin", "protobuf-compiler-grpc")
    (out / "gazecast" / "v1").mkdir(parents=True, exist_ok=True)
    base = [protoc, f"--proto_path={proto_dir}"]
    for command in ([*base, f"--python_out={out}", *PROTOS],
                    [*base, f"--grpc_out={out}", f"--plugin=protoc-gen-grpc={plugin}",
                     *WITH_SERVICE]):
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode != 0:
            raise SystemExit(f"gazecast: {' '.join(command)} failed:\n{done.stderr}")
    print(f"gazecast: stubs generated from {proto_dir} into {out / 'gazecast' / 'v1'}")


setup(cmdclass={"build_py": BuildPyWithStubs})
