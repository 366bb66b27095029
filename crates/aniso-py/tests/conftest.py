"""Shared fixtures: the independent Rust references the package is checked against.

- `calculator`: `cargo xtask contact --batch` in a subprocess (the JSON calculator);
- `ffi`: contact-ffi's C ABI (the fast law's Rust API as C sees it), loaded with ctypes.

Both are built with cargo's `test` profile from the workspace (as CI's `cargo test` builds them).
"""

import ctypes
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
PROFILE = os.environ.get("ANISO_DEM_REFERENCE_PROFILE", "test")


def cargo(*args, **kw):
    return subprocess.run(["cargo", *args], cwd=ROOT, check=True, **kw)


@pytest.fixture(scope="session")
def calculator():
    """answers(queries) -> the calculator's output objects, one per query (dicts)."""
    cargo("build", "-q", "--profile", PROFILE, "-p", "xtask")

    def answers(queries):
        text = "".join(json.dumps(q) + "\n" for q in queries)
        r = subprocess.run(
            ["cargo", "run", "-q", "--profile", PROFILE, "-p", "xtask", "--", "contact", "--batch"],
            cwd=ROOT, input=text, capture_output=True, text=True,
        )
        out = [json.loads(line) for line in r.stdout.splitlines()]
        assert len(out) == len(queries), r.stderr
        return out

    return answers


class Ffi:
    """contact-ffi's table handles and batch composite moduli."""

    def __init__(self, path):
        lib = ctypes.CDLL(str(path))
        p, d = ctypes.c_void_p, ctypes.POINTER(ctypes.c_double)
        lib.aniso_table_open.argtypes = [ctypes.c_char_p, ctypes.POINTER(p)]
        lib.aniso_table_close.argtypes = [p]
        lib.aniso_composite_moduli.argtypes = [p, p, ctypes.c_size_t, d, d, d, d]
        lib.aniso_last_error.restype = ctypes.c_char_p
        self.lib = lib

    def open(self, path):
        h = ctypes.c_void_p()
        status = self.lib.aniso_table_open(str(path).encode(), ctypes.byref(h))
        assert status == 0, self.lib.aniso_last_error()
        return h

    def composite_moduli(self, t1, q1, normals, t2=None, q2=None):
        def ptr(a):
            return None if a is None else a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))

        q1, normals = np.ascontiguousarray(q1), np.ascontiguousarray(normals)
        q2 = None if q2 is None else np.ascontiguousarray(q2)
        out = np.full(len(normals), np.nan)
        status = self.lib.aniso_composite_moduli(
            t1, t2, len(normals), ptr(q1), ptr(q2), ptr(normals), ptr(out)
        )
        assert status == 0, self.lib.aniso_last_error()
        return out


@pytest.fixture(scope="session")
def ffi():
    r = cargo(
        "build", "--profile", PROFILE, "-p", "contact-ffi", "--message-format=json",
        capture_output=True, text=True,
    )
    for line in r.stdout.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == "contact_ffi":
            for f in msg["filenames"]:
                if f.endswith((".so", ".dylib")):
                    return Ffi(f)
    pytest.fail("cargo built no contact-ffi shared library")
