"""Everything of ours that reaches past pymunk's public API, in one module.

pymunk's Python wrappers (attribute hooks, ``Space.step``'s deferred add/remove bookkeeping,
``pymunk.batch``'s per-call argument building) cost more than the physics at this scene size,
so the worlds' per-step work calls Chipmunk's C functions directly on the handles behind
pymunk's objects. The batched world also moves a scene between spaces with its cached contacts
and reads every body of a space in one C iteration. None of that is pymunk's public API: it is
why ``pyproject.toml`` pins ``pymunk>=7.4,<8`` (7.4 is the version tested; a major version may
rename any of it). Nothing adds or removes bodies while Chipmunk steps, which is what makes
the direct calls safe; all construction goes through pymunk's public API.
"""

from __future__ import annotations

import numpy as np
import pymunk
import pymunk.batch as pb
from pymunk._chipmunk import ffi
from pymunk._chipmunk import lib as cp

# Chipmunk's own functions, on the handles ``handle`` gives.
step_space = cp.cpSpaceStep
set_max_force = cp.cpConstraintSetMaxForce
body_position = cp.cpBodyGetPosition
body_velocity = cp.cpBodyGetVelocity
body_angle = cp.cpBodyGetAngle
body_angular_velocity = cp.cpBodyGetAngularVelocity
set_body_velocity = cp.cpBodySetVelocity
set_body_angular_velocity = cp.cpBodySetAngularVelocity
set_shape_id_counter = cp.cpSpaceSetShapeIDCounter

BODY_FIELDS = (
    pb.BodyFields.ANGLE
    | pb.BodyFields.POSITION
    | pb.BodyFields.VELOCITY
    | pb.BodyFields.ANGULAR_VELOCITY
)
"""what a bulk read gets of each body"""


def handle(obj: pymunk.Space | pymunk.Body | pymunk.Constraint | pymunk.Shape):
    """The Chipmunk pointer behind a pymunk object."""
    if isinstance(obj, pymunk.Body):
        return obj._body
    if isinstance(obj, pymunk.Shape):
        return obj._shape
    if isinstance(obj, pymunk.Constraint):
        return obj._constraint
    if isinstance(obj, pymunk.Space):
        return obj._space
    raise TypeError(f"no Chipmunk handle behind {obj!r}")


def body_columns() -> tuple[int, dict[str, int]]:
    """(float stride, first column of angle, pos, vel and omega) of a bulk read's rows."""
    layout = pb.get_body_layout(BODY_FIELDS)
    columns = {
        "angle": layout[pb.BodyFields.ANGLE][0],
        "pos": layout[pb.BodyFields.POSITION][0],
        "vel": layout[pb.BodyFields.VELOCITY][0],
        "omega": layout[pb.BodyFields.ANGULAR_VELOCITY][0],
    }
    return layout.float_stride, columns


def body_ids(space: pymunk.Space) -> list[int]:
    """The ids of a space's bodies, in the order a bulk read gives them."""
    ids = pb.Buffer()
    pb.get_space_bodies(space, pb.BodyFields.BODY_ID, ids)
    return np.frombuffer(ids.int_buf(), dtype=np.uintp).tolist()


class BulkRead:
    """``pymunk.batch``'s get over one space, with prebuilt C arguments.

    The get fills this space's own array (with room to spare: pymunk grows a full buffer by
    ``realloc``, which memory NumPy owns must never meet). The C iterator is called directly:
    ``get_space_bodies``'s Python wrapper costs more than the copy itself at this size.
    """

    _SPARE_RECORDS = 4

    def __init__(self, space: pymunk.Space, capacity: int, stride: int):
        self._ptr = space._space
        self._stride = stride
        self._records = np.zeros((capacity + self._SPARE_RECORDS) * stride)
        self._read = pb.Buffer()
        self._read.set_float_buf(self._records)
        self._get = pb.ffi.new("pmBatchedData *")
        self._get.fields = BODY_FIELDS.value
        self._get.floatArray = self._read._float_arr
        self._get.intArray = self._read._int_arr
        self._get_fn = pb.ffi.addressof(pb.lib, "pmSpaceBodyGetIteratorFuncBatched")
        self.resize(len(body_ids(space)))

    def resize(self, n_bodies: int) -> None:
        """The space now holds ``n_bodies`` bodies."""
        self.n_bodies = n_bodies
        self._size = n_bodies * self._stride
        self.rows = self._records[: self._size].reshape(n_bodies, self._stride)

    def read(self) -> np.ndarray:
        self._read._float_arr.num = 0
        pb.lib.cpSpaceEachBody(self._ptr, self._get_fn, self._get)
        if self._read._float_arr.num != self._size:
            raise RuntimeError("a space's bodies changed under its batch buffer")
        return self.rows


def copy_contacts(
    home: pymunk.Space, shapes: set, stand_in: dict, stamp_from: pymunk.Space | None = None
) -> list:
    """New arbiters, copies (contacts and cached impulses included) of those of ``home``
    between one of ``shapes`` (Chipmunk handles) and anything else that its last step used,
    with ``stand_in`` mapping a shape of ``home`` to the one of the space they go to.
    ``cpSpaceAddCachedArbiter`` (``add_contacts``) gives an arbiter back as one in use, so an
    arbiter parted less than Chipmunk's collision persistence ago (3 substeps) cannot be
    given back as parted: it is dropped, and should the pair touch again within those
    substeps, its first step in the new space starts from no impulse."""
    stamp = cp.cpSpaceGetTimestamp(home._space)
    out = []
    # pymunk's own enumeration of the cached arbiters (what its Space.copy uses)
    for old in home._get_arbiters():
        if (old.a not in shapes and old.b not in shapes) or old.stamp != stamp:
            continue
        arb = cp.cpArbiterNew(stand_in.get(old.a, old.a), stand_in.get(old.b, old.b))
        arb.e, arb.u, arb.surface_vr, arb.n = old.e, old.u, old.surface_vr, old.n
        # cpSpaceAddCachedArbiter copies these into the space's buffer and frees them
        arb.contacts = cp.cpContactArrAlloc(old.count)
        ffi.memmove(arb.contacts, old.contacts, old.count * ffi.sizeof("struct cpContact"))
        arb.count, arb.stamp = old.count, old.stamp
        arb.state = cp.CP_ARBITER_STATE_NORMAL  # as cpSpaceStep starts every arbiter in use
        out.append(arb)
    return out


def move_bodies(
    home: pymunk.Space, own: pymunk.Space, items: list, contacts: list, hash_ids: dict
) -> None:
    """Add ``items`` (already removed from ``home``) to ``own`` with their shapes' old hash ids,
    after ``own`` takes over ``home``'s clock and last time step (Chipmunk scales cached
    impulses by the ratio of time steps), then give ``own`` the copied ``contacts``."""
    hp, op = home._space, own._space
    cp.cpSpaceSetCurrentTimeStep(op, cp.cpSpaceGetCurrentTimeStep(hp))
    cp.cpSpaceSetTimestamp(op, cp.cpSpaceGetTimestamp(hp))
    next_id = cp.cpSpaceGetShapeIDCounter(op)
    for item in items:
        if item in hash_ids:
            cp.cpSpaceSetShapeIDCounter(op, hash_ids[item])
        own.add(item)
    cp.cpSpaceSetShapeIDCounter(op, max(next_id, *(h + 1 for h in hash_ids.values())))


def add_contacts(space: pymunk.Space, contacts: list) -> None:
    for arb in contacts:
        cp.cpSpaceAddCachedArbiter(space._space, arb)


def hash_id(shape: pymunk.Shape) -> int:
    return cp.cpShapeGetHashID(shape._shape)
