"""Rewrites the mujoco wheel in .whl/ without mujoco/experimental/ (the studio viewer and its web
client: 15 of the wheel's 25 MiB, which neither MJX nor mjx_soccer imports), so that the tracked
tree and the carried wheels stay under the device's 64 MiB a call.

  python3 benchmarks/slim_mujoco_wheel.py .whl/mujoco-3.17.0-cp312-*.whl  [--keep DIR]

The original is moved to DIR (default wheels-full beside the repository); the slim wheel
takes its name, with its RECORD listing only what it holds.
"""
import argparse
import os
import pathlib
import shutil
import zipfile

DROP = ("mujoco/experimental/",)
REPO = pathlib.Path(__file__).resolve().parent.parent


def slim(src: pathlib.Path, dst: pathlib.Path) -> tuple[int, int]:
    dropped = 0
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            name = info.filename
            if name.startswith(DROP):
                dropped += info.compress_size
                continue
            data = zin.read(name)
            if name.endswith(".dist-info/RECORD"):
                data = "".join(line for line in data.decode().splitlines(keepends=True)
                               if not line.startswith(DROP)).encode()
            zout.writestr(info, data)
    return dropped, dst.stat().st_size


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("wheel", type=pathlib.Path)
    p.add_argument("--keep", type=pathlib.Path, default=REPO.parent / "wheels-full")
    a = p.parse_args(argv)
    if not a.wheel.name.startswith("mujoco-") or a.wheel.suffix != ".whl":
        p.error(f"wheel={a.wheel}: expected a mujoco-*.whl file")
    if not a.wheel.is_file():
        p.error(f"wheel={a.wheel}: no such file")
    original = a.keep / a.wheel.name
    if original.resolve() == a.wheel.resolve():
        p.error(f"--keep={a.keep}: --keep must be another folder than the wheel's (its slim copy would replace it)")
    try:
        with zipfile.ZipFile(a.wheel) as z:
            if not any(n.startswith(DROP) for n in z.namelist()):
                print(f"{a.wheel}: already slim")
                return
    except zipfile.BadZipFile:
        p.error(f"wheel={a.wheel}: not a wheel (zip)")
    partial = a.wheel.with_name(a.wheel.name + ".partial")  # pip's *.whl glob does not take it
    try:
        dropped, size = slim(a.wheel, partial)
    except BaseException:
        partial.unlink(missing_ok=True)
        raise
    a.keep.mkdir(parents=True, exist_ok=True)
    shutil.move(a.wheel, original)
    os.replace(partial, a.wheel)
    print(f"{a.wheel}: {size / 2**20:.1f} MiB ({dropped / 2**20:.1f} MiB of mujoco/experimental/ left out); "
          f"the original is {original}")


if __name__ == "__main__":
    main()
