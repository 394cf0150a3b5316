"""What the python end-to-end tests share: counted checks, running a command, reading a PNG's
size, finding the granwave executable. Imported by test_figures.py and test_packing_figure.py."""

import os
import struct
import subprocess

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

_counts = {"passed": 0, "failed": 0}


def check(condition, message, detail=""):
    """Count one check; print it, with `detail` (command output) when it fails."""
    if condition:
        _counts["passed"] += 1
        print(f"ok   {message}")
    else:
        _counts["failed"] += 1
        print(f"FAIL {message}")
        if detail:
            print("     " + str(detail).strip().replace("\n", "\n     "))
    return bool(condition)


def passed():
    return _counts["passed"]


def failed():
    return _counts["failed"]


def run(cmd, timeout=240):
    print("$ " + " ".join(cmd), flush=True)
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        return subprocess.CompletedProcess(cmd, 124, e.stdout or "", f"timed out after {timeout} s")


def png_size(path):
    """(width, height) from the IHDR chunk, or None when the file does not start like a PNG."""
    with open(path, "rb") as fh:
        head = fh.read(33)
    if len(head) < 33 or head[:8] != PNG_SIGNATURE or head[12:16] != b"IHDR":
        return None
    return struct.unpack(">II", head[16:24])


def find_binary(arg):
    return os.path.join(arg, "granwave") if os.path.isdir(arg) else arg
