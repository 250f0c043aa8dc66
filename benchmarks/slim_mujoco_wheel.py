"""Rewrites the mujoco wheel in .whl/ without mujoco/experimental/ (the studio viewer and its web
client: 15 of the wheel's 25 MiB, which neither MJX nor mjx_soccer imports), so that the tracked
tree and the carried wheels stay under the device's 64 MiB a call.

  python3 benchmarks/slim_mujoco_wheel.py .whl/mujoco-3.17.0-cp312-*.whl  [--keep DIR]

The original is moved to DIR (default ../wheels-full, outside the repository); the slim wheel
takes its name, with its RECORD listing only what it holds.
"""
import argparse
import pathlib
import shutil
import zipfile

DROP = ("mujoco/experimental/",)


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
    p.add_argument("--keep", type=pathlib.Path, default=pathlib.Path("../wheels-full"))
    a = p.parse_args(argv)
    if not a.wheel.name.startswith("mujoco-") or a.wheel.suffix != ".whl":
        p.error(f"wheel={a.wheel}: expected a mujoco-*.whl file")
    if not a.wheel.is_file():
        p.error(f"wheel={a.wheel}: no such file")
    with zipfile.ZipFile(a.wheel) as z:
        if not any(n.startswith(DROP) for n in z.namelist()):
            print(f"{a.wheel}: already slim")
            return
    a.keep.mkdir(parents=True, exist_ok=True)
    original = a.keep / a.wheel.name
    shutil.move(a.wheel, original)
    partial = a.wheel.with_name(a.wheel.name + ".partial")  # pip would take a half-written wheel
    dropped, size = slim(original, partial)
    partial.rename(a.wheel)
    print(f"{a.wheel}: {size / 2**20:.1f} MiB ({dropped / 2**20:.1f} MiB of mujoco/experimental/ left out); "
          f"the original is {original}")


if __name__ == "__main__":
    main()
