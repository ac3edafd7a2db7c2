"""Builds the package with the API's generated modules (gyrocomp/v1).

The messages and stubs are generated at build time from the repository's
proto/ folder (or $GYROCOMP_PROTO_DIR) with protoc and its gRPC Python
plugin, the tools Debian ships (protobuf-compiler, protobuf-compiler-grpc),
so they always match the protos and never come from a PYTHONPATH into build/.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
PROTOS = ["gyrocomp/v1/spec.proto", "gyrocomp/v1/result.proto", "gyrocomp/v1/snapshot.proto",
          "gyrocomp/v1/service.proto"]


def _proto_dir() -> str:
    candidates = [os.environ.get("GYROCOMP_PROTO_DIR"), os.path.join(HERE, "..", "..", "proto"),
                  os.path.join(HERE, "proto")]
    for folder in candidates:
        if folder and all(os.path.isfile(os.path.join(folder, p)) for p in PROTOS):
            return os.path.abspath(folder)
    sys.exit("gyrocomp: cannot find the API's .proto files (looked in $GYROCOMP_PROTO_DIR, "
             f"{os.path.join(HERE, '..', '..', 'proto')} and {os.path.join(HERE, 'proto')}); "
             "build from the repository's client/python, or set GYROCOMP_PROTO_DIR")


def _tool(name: str, package: str) -> str:
    path = os.environ.get(name.upper().replace("-", "_")) or shutil.which(name)
    if not path:
        sys.exit(f"gyrocomp: {name} is needed to generate the API's Python modules; "
                 f"install it (Debian: apt-get install {package})")
    return path


class BuildWithApi(build_py):
    """build_py, then protoc into the build's gyrocomp/v1."""

    def run(self) -> None:
        super().run()
        proto_dir = _proto_dir()
        protoc = _tool("protoc", "protobuf-compiler")
        plugin = _tool("grpc_python_plugin", "protobuf-compiler-grpc")
        out = os.path.abspath(self.build_lib)
        os.makedirs(os.path.join(out, "gyrocomp", "v1"), exist_ok=True)
        include = ["-I", proto_dir]
        if os.path.isdir("/usr/include/google/protobuf"):
            include += ["-I", "/usr/include"]
        subprocess.run([protoc, *include, f"--python_out={out}", *PROTOS], cwd=proto_dir, check=True)
        subprocess.run([protoc, *include, f"--plugin=protoc-gen-grpc_python={plugin}",
                        f"--grpc_python_out={out}", "gyrocomp/v1/service.proto"], cwd=proto_dir, check=True)


setup(cmdclass={"build_py": BuildWithApi})
