"""Build the flopgrind Valgrind tool (flopgrind.c) and count the flops of the benchmark kernels
with it (run.py's "flops" section; bench/README.md, "Flop counts").

The tool is built against the headers and static libraries that Debian's ``valgrind`` package
ships (``/usr/include/valgrind``, ``libcoregrind-<platform>.a``, ``libvex-<platform>.a``), with
the link line of Valgrind's own tools, into ``<build>/flopgrind/lib``. That directory gets links
to everything else of Valgrind's tool directory, so ``VALGRIND_LIB`` pointed at it lets
``valgrind --tool=flopgrind`` find the new tool next to the stock ones.
"""

from __future__ import annotations

import os
import platform
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent

# (platform name, the VGA_/VGP_ defines) per machine architecture
PLATFORMS = {
    "x86_64": ("amd64-linux", ["VGA_amd64=1", "VGO_linux=1", "VGP_amd64_linux=1"]),
    "aarch64": ("arm64-linux", ["VGA_arm64=1", "VGO_linux=1", "VGP_arm64_linux=1"]),
}
TOOL_DIRS = [
    "/usr/libexec/valgrind",
    "/usr/lib/x86_64-linux-gnu/valgrind",
    "/usr/lib/aarch64-linux-gnu/valgrind",
    "/usr/lib/valgrind",
    "/usr/local/libexec/valgrind",
    "/usr/local/lib/valgrind",
]
HEADER_DIRS = ["/usr/include/valgrind", "/usr/local/include/valgrind"]

LINE = re.compile(
    r"flopgrind: region=(?P<label>\S+) set=(?P<set>\w+) iterations=(?P<n>\d+) "
    r"flops=(?P<flops>\d+)(?P<kinds>(?: \w+=\d+)*)"
)


class Unavailable(RuntimeError):
    """Valgrind, its tool headers or its static libraries are missing: no counts here."""


def _find(dirs: list[str], name: str) -> Path | None:
    for d in dirs:
        if (Path(d) / name).exists():
            return Path(d)
    return None


def build_tool(build_dir: Path) -> Path:
    """Build flopgrind into ``build_dir/flopgrind/lib`` (once) and return that directory, the
    VALGRIND_LIB for running it. Raises Unavailable with the reason when it cannot be built."""
    if shutil.which("valgrind") is None:
        raise Unavailable("valgrind is not installed (apt-get install valgrind)")
    arch = platform.machine()
    if arch not in PLATFORMS:
        raise Unavailable(f"no flopgrind build for the architecture {arch!r}")
    plat, defines = PLATFORMS[arch]
    tools = _find(TOOL_DIRS, f"memcheck-{plat}")
    libs = _find(TOOL_DIRS, f"libcoregrind-{plat}.a")
    headers = _find(HEADER_DIRS, "pub_tool_tooliface.h")
    if tools is None or libs is None or headers is None:
        raise Unavailable(
            "Valgrind's tool headers or static libraries are missing (Debian's valgrind package "
            f"ships them): tools {tools}, libraries {libs}, headers {headers}"
        )
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise Unavailable("no C compiler (cc) for the flopgrind tool")
    lib_dir = build_dir / "flopgrind" / "lib"
    lib_dir.mkdir(parents=True, exist_ok=True)
    tool = lib_dir / f"flopgrind-{plat}"
    sources = [HERE / "flopgrind.c", HERE / "flopgrind.h"]
    if not tool.exists() or tool.stat().st_mtime < max(s.stat().st_mtime for s in sources):
        obj = lib_dir.parent / "flopgrind.o"
        compile_cmd = [cc, "-c", "-O2", "-std=gnu99", "-Wall", "-Wno-unused-parameter"]
        compile_cmd += ["-fno-stack-protector", "-fno-builtin", "-fno-pie", "-fno-PIC"]
        compile_cmd += [f"-D{d}" for d in defines]
        compile_cmd += [f"-I{headers}", f"-I{HERE}", str(HERE / "flopgrind.c"), "-o", str(obj)]
        # Valgrind's own link line for a tool: static, its own start-up, loaded at 0x58000000
        link_cmd = [cc, "-o", str(tool), "-static", "-nodefaultlibs", "-nostartfiles"]
        link_cmd += ["-u", "_start", "-Wl,--build-id=none", "-Wl,-Ttext-segment=0x58000000"]
        link_cmd += [str(obj), str(libs / f"libcoregrind-{plat}.a")]
        link_cmd += [str(libs / f"libvex-{plat}.a"), "-lgcc", str(libs / f"libgcc-sup-{plat}.a")]
        for cmd in (compile_cmd, link_cmd):
            print("+ " + " ".join(cmd), file=sys.stderr)
            done = subprocess.run(cmd, capture_output=True, text=True, check=False)
            if done.returncode != 0:
                raise Unavailable(f"building flopgrind failed:\n{done.stderr.strip()}")
    # the rest of Valgrind's tool directory (preload objects, suppressions, other tools)
    for entry in tools.iterdir():
        link = lib_dir / entry.name
        if not link.exists() and not link.is_symlink():
            link.symlink_to(entry)
    return lib_dir


def parse(text: str) -> dict[str, dict[str, Any]]:
    """flopgrind's region lines -> {label: {"program": counts, "libm": counts}}, every count per
    call (divided by the region's iterations)."""
    out: dict[str, dict[str, Any]] = {}
    for m in LINE.finditer(text):
        n = int(m["n"])
        counts: dict[str, float] = {"flops": int(m["flops"]) / n}
        for kv in m["kinds"].split():
            key, value = kv.split("=")
            counts[key] = int(value) / n
        out.setdefault(m["label"], {})[m["set"]] = counts
    out.pop("whole-program", None)
    return out


def count(lib_dir: Path, exe: Path, iterations: int, extra: list[str]) -> dict[str, Any]:
    """Run ``exe --count-flops iterations`` under flopgrind; the parsed counts per kernel."""
    cmd = ["valgrind", "--tool=flopgrind", str(exe), "--count-flops", str(iterations), *extra]
    print(f"+ VALGRIND_LIB={lib_dir} " + " ".join(cmd), file=sys.stderr)
    env = dict(os.environ, VALGRIND_LIB=str(lib_dir))
    done = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
    if done.returncode != 0:
        raise RuntimeError(
            f"{exe.name} under flopgrind failed with exit code {done.returncode}:\n"
            + done.stderr[-4000:]
        )
    counts = parse(done.stderr)
    if not counts:
        raise RuntimeError(f"{exe.name} under flopgrind printed no region:\n{done.stderr[-4000:]}")
    return counts
