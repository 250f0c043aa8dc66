"""Checkpoints (orbax CheckpointManager: atomic, latest kept) and small atomic file writes."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile

import jax
import orbax.checkpoint as ocp
from flax import serialization


def manager(directory: str, keep: int) -> ocp.CheckpointManager:
    options = ocp.CheckpointManagerOptions(max_to_keep=keep, create=True)
    return ocp.CheckpointManager(os.path.abspath(directory), options=options)


def _leaves(tree) -> dict:
    """{path: leaf} for every non-empty leaf (orbax refuses zero-size arrays, e.g. MJX's `act`)."""
    return {jax.tree_util.keystr(p): x for p, x in jax.tree_util.tree_leaves_with_path(tree) if x.size}


def save(mngr: ocp.CheckpointManager, step: int, tree) -> None:
    """Starts saving tree as checkpoint `step` and returns once its arrays are on the host (so the
    caller may donate them to the next chunk); a background thread writes them to a temporary
    folder and renames it when complete, so a run killed mid-write keeps its previous checkpoint.
    The next save, mngr.wait_until_finished() and mngr.close() wait for the write."""
    mngr.save(step, args=ocp.args.StandardSave(_leaves(tree)))


def restore(mngr: ocp.CheckpointManager, like):
    """Restores the latest checkpoint into the structure, shapes and shardings of `like`."""
    step = mngr.latest_step()
    abstract = jax.tree.map(ocp.utils.to_shape_dtype_struct, _leaves(like))
    saved = mngr.restore(step, args=ocp.args.StandardRestore(abstract))
    paths, treedef = jax.tree_util.tree_flatten_with_path(like)
    leaves = [saved.get(jax.tree_util.keystr(p), x) for p, x in paths]
    return step, jax.tree_util.tree_unflatten(treedef, leaves)


@contextlib.contextmanager
def atomic_path(path: str, suffix: str = ""):
    """Yields a temporary path in path's folder; on success renames it to path, on failure
    deletes it, so that path holds either its old content or the whole new file."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=suffix)
    os.close(fd)
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # the permissions open() would give, not mkstemp's 0600
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_atomic(path: str, data: bytes) -> None:
    """Writes data to path through a temporary file in the same folder and a rename."""
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())


def write_json(path: str, value) -> None:
    write_atomic(path, (json.dumps(value, indent=2, sort_keys=True) + "\n").encode())


def save_params(path: str, params, meta: dict) -> None:
    """Actor parameters (a pytree) and a JSON-able description, as one msgpack file."""
    blob = serialization.msgpack_serialize({"params": serialization.to_state_dict(jax.device_get(params)),
                                            "meta": json.dumps(meta)})
    write_atomic(path, blob)


def load_params(path: str):
    """Returns (params as nested dicts of numpy arrays, meta dict). A file that is not one
    save_params wrote raises ValueError naming the file."""
    with open(path, "rb") as f:
        data = f.read()
    try:
        blob = serialization.msgpack_restore(data)
        return blob["params"], json.loads(blob["meta"])
    except Exception as e:  # msgpack's own errors, a map without params or meta, meta not JSON
        from mjx_soccer.config import reason
        raise ValueError(f"{path!r} is not a policy file (save_params's msgpack of params and meta): "
                         f"{reason(e)}") from e
