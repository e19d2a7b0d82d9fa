"""Batched screw-theory kernels: forward kinematics, Jacobians, chain dynamics and inverse
kinematics of robot arms, over batches of configurations, on the f64 reference, the fast f32
CPU path or any GPU (WGSL through wgpu). NumPy in, NumPy out.

Conventions (the project's CONVENTIONS.md): poses are 4x4 ``[[R, p], [0, 1]]`` in the base
frame; twists and Jacobian rows are ``(ω, v)``, angular first; joints are in ``joint_names``
order; SI units.

>>> import numpy as np, screwbatch as sb
>>> arm = sb.Robot("panda")
>>> arm.dof, arm.tip
(7, 'panda_hand')
>>> T = arm.fk(np.zeros(7))
>>> T.shape, (np.round(T[:3, 3], 3) + 0.0).tolist()
((4, 4), [0.088, 0.0, 0.926])
>>> T, J = arm.fk(np.zeros((5, 7)), jacobian="world-aligned")
>>> T.shape, J.shape
((5, 4, 4), (5, 6, 7))

Every computing method takes ``backend="cpu-ref" | "cpu" | "gpu"`` (or a ``Gpu``) and
``precision="f32" | "f64" | None``, as the command line does: by default the input's dtype,
f64 on ``"cpu"`` being the reference on every core and f32 the SIMD path. Results come back in
the input's dtype.

Arrays may be float32 or float64 of either byte order, in any memory order (or integers, taken
as float64). A bad argument is a ``ValueError`` that names it; Ctrl-C stops a long call (a study,
inverse kinematics, a large batch) within a fraction of a second with ``KeyboardInterrupt``.
"""

from __future__ import annotations

import json
import math
import numbers
import operator
import os

import numpy as np

from . import _screwbatch
from ._screwbatch import Gpu, adapters, builtins

__all__ = ["Robot", "Spring", "Gpu", "View", "ipc", "adapters", "builtins", "capability", "merge_workspace", "place", "view", "workspace"]

# The library's defaults, taken rather than restated (the command line's are the same).
_DEFAULTS = _screwbatch.DEFAULTS
_WORKSPACE, _CAPABILITY, _IK = _DEFAULTS["workspace"], _DEFAULTS["capability"], _DEFAULTS["ik"]
_STANDARD_GRAVITY = tuple(_DEFAULTS["gravity"])


def _prepare(x, name, item_ndim, keep_float32=False, dtype=None):
    """``x`` as a C-contiguous float64 array (float32 kept as float32 with ``keep_float32``, or
    of ``dtype`` where given) with a leading batch axis (added for a single item), whether it
    was float32, and whether it was a single item. A C-contiguous array of the dtype it is
    computed in, in the machine's byte order, passes through without a copy; anything else (the
    other byte order, another memory order, integers) is converted once."""
    try:
        a = np.asarray(x)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: not an array of numbers ({e})") from None
    if a.dtype.kind == "f" and a.dtype.itemsize == 4:
        f32 = True
    elif (a.dtype.kind == "f" and a.dtype.itemsize == 8) or a.dtype.kind in "iub":
        f32 = False
    else:
        raise ValueError(f"{name}: dtype {a.dtype}, expected float32 or float64")
    single = a.ndim == item_ndim
    if single:
        a = a[np.newaxis]
    if dtype is None:
        dtype = np.float32 if (f32 and keep_float32) else np.float64
    return np.ascontiguousarray(a, dtype=dtype), f32, single


# The largest count the extension takes (a u64), and a shard's parts (u32).
_U64 = 2**64 - 1
_U32 = 2**32 - 1


def _shown(value):
    """``value`` as an error message shows it: NumPy's scalars as the Python numbers they hold
    (``2.5``, not ``np.float64(2.5)``)."""
    return repr(value.item() if isinstance(value, np.generic) else value)


def _count(value, name, maximum=_U64):
    """``value`` as an int, for an argument that counts (samples, seeds) or indexes (a seed, a
    shard): a whole number from 0 to ``maximum``, such as ``8``, ``np.int64(8)`` or ``1e6``; else
    a ``ValueError`` that names the argument (a fraction, a bool, NaN, a negative number, text).
    Whether the count is in its argument's range is the library's to say, by the same name.

    >>> _count(1e6, "samples"), _count(np.uint8(3), "seeds")
    (1000000, 3)
    >>> _count(2.5, "seeds")
    Traceback (most recent call last):
    ...
    ValueError: seeds=2.5: give a whole number from 0 to 18446744073709551615
    """
    n = None
    if not isinstance(value, (bool, np.bool_)):
        try:
            n = operator.index(value)
        except TypeError:
            if isinstance(value, numbers.Real) and math.isfinite(value) and float(value).is_integer():
                n = int(value)
    if n is None or not 0 <= n <= maximum:
        raise ValueError(f"{name}={_shown(value)}: give a whole number from 0 to {maximum}")
    return n


def _real(value, name):
    """``value`` as a float, for an argument that is a quantity (voxel, tolerance,
    sigma_threshold): a finite real number; else a ``ValueError`` that names the argument
    (NaN, infinity, a bool, text). Whether it is in its argument's range (above 0, below 1) is
    the library's to say, by the same name.

    >>> _real(np.float32(0.5), "voxel")
    0.5
    >>> _real(float("nan"), "sigma_threshold")
    Traceback (most recent call last):
    ...
    ValueError: sigma_threshold=nan: give a finite number
    """
    if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)) and math.isfinite(value):
        return float(value)
    raise ValueError(f"{name}={_shown(value)}: give a finite number")


def _flag(value, name):
    """``value`` as a bool: ``True`` or ``False`` (NumPy's too, and 1 or 0); else a
    ``ValueError`` that names the argument (``"no"`` is true to ``bool``, and not taken here)."""
    if isinstance(value, (bool, np.bool_)) or (isinstance(value, numbers.Integral) and value in (0, 1)):
        return bool(value)
    raise ValueError(f"{name}={_shown(value)}: give True or False")


def _text(value, name, optional=False):
    """``value``, for an argument that is a name (a robot, a sampler, a precision): a str (or
    None where ``optional``); else a ``ValueError`` that names the argument. Which names are
    known is the library's to say."""
    if isinstance(value, str) or (optional and value is None):
        return value
    raise ValueError(f"{name}={value!r}: give a str{' or None' if optional else ''}")


def _robot(robot):
    """The extension's robot of ``robot``, a ``screwbatch.Robot``; else a ``ValueError``."""
    if not isinstance(robot, Robot):
        raise ValueError(f"robot={robot!r}: give a screwbatch.Robot")
    return robot._chain()


def _frames(frames):
    """``frames=``: ``"all"``, a link's name, or a list of names, as the extension takes them."""
    if isinstance(frames, str):
        return frames
    try:
        names = list(frames)
    except TypeError:
        raise ValueError(f"frames={frames!r}: give 'all', a link's name or a list of them") from None
    if not names or not all(isinstance(n, str) for n in names):
        raise ValueError(f"frames={frames!r}: give 'all', a link's name or a list of them")
    return names


def _weights(weights):
    """``weights=``: one ``(position, orientation)`` pair of finite numbers per frame; else a
    ``ValueError`` that names the pair (whether each is ≥ 0 is the library's to say)."""
    try:
        pairs = list(weights)
    except TypeError:
        pairs = None
    if pairs is None or isinstance(weights, (str, bytes)):
        raise ValueError(f"weights={weights!r}: give one (position, orientation) pair per frame")
    out = []
    for k, pair in enumerate(pairs):
        try:
            p, o = pair
        except (TypeError, ValueError):
            raise ValueError(f"weights[{k}]={pair!r}: give a (position, orientation) pair") from None
        out.append((_real(p, f"weights[{k}][0]"), _real(o, f"weights[{k}][1]")))
    return out


def _asked(backend, precision, f32_input):
    """A call's backend as the extension reads it: ``(name, gpu, precision, f32_input)``."""
    name, gpu = _backend(backend)
    return name, gpu, _text(precision, "precision", optional=True), f32_input


def _backend(backend):
    if isinstance(backend, Gpu):
        return "gpu", backend
    if not isinstance(backend, str):
        raise ValueError(f"backend={backend!r}: give 'cpu-ref', 'cpu', 'gpu' or a screwbatch.Gpu")
    return backend, None


class Robot:
    """A robot: the serial chain from its base link to a tip link (``Robot("panda")``, see
    ``builtins()``; ``Robot.from_urdf(path, tip=...)``), and its whole kinematic tree on a
    ``base`` of ``"fixed"``, ``"free"`` or ``"planar"``.

    On a fixed base with a tip (``tip``, a built-in's tool link, or a file's single leaf), the
    calls without ``frames`` are the chain's, ``(N, dof)``, as they always were. On a free or
    planar base, or for a file with several leaves and no tip, the robot is its whole tree:
    configurations are ``(N, nq)`` (a free base's ``x y z qw qx qy qz`` first), velocities,
    accelerations and forces ``(N, nv)`` (its body twist ``wx wy wz vx vy vz`` first), and
    ``fk``/``jacobian`` take ``frames``. A call with ``frames=`` always runs on the tree.

    What the loader tolerated in the file (a mimic of a missing joint, several trees) is issued
    as a ``UserWarning``, as the command line prints it; non-physical inertias are warned about
    at the first dynamics call, and refused with ``strict_inertia=True``.

    >>> import screwbatch as sb
    >>> arm = sb.Robot("ur5e")
    >>> arm.joint_names[:2]
    ['shoulder_pan_joint', 'shoulder_lift_joint']
    >>> arm.lower.shape, arm.home.shape
    ((6,), (4, 4))
    >>> free = sb.Robot("panda", base="free")
    >>> free.nq, free.nv, free.frames[0], free.q_names[3]
    (15, 14, 'panda_link0', 'root_joint.qw')
    """

    def __init__(self, name="panda", tip=None, *, base="fixed", strict_inertia=False):
        strict = _flag(strict_inertia, "strict_inertia")
        self._load(_text(name, "name"), "builtin", "", tip, base, strict)

    def _load(self, source, kind, name, tip, base, strict_inertia):
        self._r, self._t = _screwbatch.load_model(
            source, kind, name, _text(tip, "tip", optional=True), _text(base, "base"))
        self._strict = strict_inertia

    @classmethod
    def from_urdf(cls, path, tip=None, *, base="fixed", strict_inertia=False):
        """A URDF file, cut at ``tip`` (by default the file's single leaf link), or its whole
        tree (several leaves and no tip, or a free or planar ``base``)."""
        strict = _flag(strict_inertia, "strict_inertia")
        if not isinstance(path, (str, bytes)) and not hasattr(path, "__fspath__"):
            raise ValueError(f"path={path!r}: give a file's path")
        robot = cls.__new__(cls)
        robot._load(os.fsdecode(path), "file", "", tip, base, strict)
        return robot

    @classmethod
    def from_urdf_string(cls, text, tip=None, *, name="urdf", base="fixed", strict_inertia=False):
        """URDF text, cut at ``tip``; ``name`` names it in errors and warnings."""
        strict = _flag(strict_inertia, "strict_inertia")
        robot = cls.__new__(cls)
        robot._load(_text(text, "text"), "text", _text(name, "name"), tip, base, strict)
        return robot

    def _chain(self):
        """The chain's kernels; a ``ValueError`` on a whole tree."""
        if self._r is None:
            raise ValueError(
                f"'{self.name}' is a whole tree on a {self._t.base} base (leaves: "
                f"{', '.join(self._t.leaves)}): name frames=..., or load it with a tip on a fixed base")
        return self._r

    is_tree = property(lambda self: self._r is None, doc="Whether the robot is its whole tree (no tip chain).")
    name = property(lambda self: self._t.name, doc="The robot's name (the URDF's <robot name>).")
    base = property(lambda self: self._chain().base, doc="The chain's base link.")
    tip = property(lambda self: self._chain().tip, doc="The chain's tip link.")
    dof = property(lambda self: self._chain().dof, doc="The chain's coordinates (joints that move freely).")
    joint_names = property(lambda self: self._chain().joint_names, doc="The chain's coordinates' joints, in the order of q.")
    lower = property(lambda self: self._chain().lower, doc="Lower joint limits, (dof,); -inf where there are none.")
    upper = property(lambda self: self._chain().upper, doc="Upper joint limits, (dof,); +inf where there are none.")
    home = property(lambda self: self._chain().home, doc="The tip pose at q = 0, 4x4 (Modern Robotics' M).")
    warnings = property(lambda self: (self._r or self._t).warnings, doc="What the loader tolerated in the file.")
    is_coupled = property(lambda self: self._chain().is_coupled, doc="Whether mimic joints couple the coordinates.")
    nq = property(lambda self: self._t.nq, doc="The whole tree's configuration size.")
    nv = property(lambda self: self._t.nv, doc="The whole tree's velocity size (and a frame Jacobian's columns).")
    frames = property(lambda self: self._t.frames, doc="Every link of the tree, in the order frames='all' gives them.")
    leaves = property(lambda self: self._t.leaves, doc="The tree's links that no joint hangs from.")
    q_names = property(lambda self: self._t.q_names, doc="Per coordinate of the tree's q: its joint ('root_joint.qw' for a component).")
    v_names = property(lambda self: self._t.v_names, doc="Per entry of the tree's v: its joint ('root_joint.wx' for a component).")
    tree_base = property(lambda self: self._t.base, doc="What the tree stands on: 'fixed', 'free' or 'planar'.")

    def neutral(self):
        """The tree's neutral configuration, ``(nq,)``: joints at zero, a free base at the
        identity (``qw = 1``)."""
        return self._t.neutral()

    def random(self, n, *, seed=0):
        """``n`` random configurations of the tree, ``(n, nq)``: joints uniform within their
        limits, a free or planar base within 1 m of the origin, uniformly turned. The same
        ``seed`` gives the same configurations."""
        return self._t.random(_count(n, "n"), _count(seed, "seed"))

    def integrate(self, q, v, dt=1.0):
        """The configurations reached from ``q`` ``(N, nq)`` by the velocities ``v`` ``(N, nv)``
        held for ``dt``: a free base by the SE(3) exponential of its body twist.

        >>> import numpy as np, screwbatch as sb
        >>> r = sb.Robot("panda", base="free")
        >>> v = np.zeros(r.nv); v[3] = 1.0   # 1 m/s along the base's own x
        >>> r.integrate(r.neutral(), v, 0.5)[:3].tolist()
        [0.5, 0.0, 0.0]
        """
        q, _, single = _prepare(q, "q", 1, dtype=np.float64)
        v = _prepare(v, "v", 1, dtype=np.float64)[0]
        out = self._t.integrate(q, v, _real(dt, "dt"))
        return out[0] if single else out

    def difference(self, q0, q1):
        """The velocities ``(N, nv)`` that ``integrate`` turns from ``q0`` into ``q1`` in unit
        time (the shortest turn of a free or planar base)."""
        q0, _, single = _prepare(q0, "q0", 1, dtype=np.float64)
        q1 = _prepare(q1, "q1", 1, dtype=np.float64)[0]
        out = self._t.difference(q0, q1)
        return out[0] if single else out

    def jacobian(self, q, frames=None, frame="space", *, backend="cpu", precision=None):
        """Jacobians in ``frame`` (``"space"``, ``"body"`` or ``"world-aligned"``), rows
        ``(ω, v)``. With ``frames`` (``"all"``, a link's name, or a list), those of the tree's
        frames at configurations ``(N, nq)``: ``(N, F, 6, nv)``, zero in the columns that do not
        move a frame. Without, the chain's at its tip: ``(N, 6, dof)``.

        >>> import numpy as np, screwbatch as sb
        >>> r = sb.Robot("panda", base="free")
        >>> J = r.jacobian(r.neutral(), frames=["panda_link0"], frame="body")
        >>> J.shape, bool(np.allclose(J[0, :, :6], np.eye(6)))
        ((1, 6, 14), True)
        """
        if frames is None:
            return self.fk(q, jacobian=frame, backend=backend, precision=precision)[1]
        q, f32_in, single = _prepare(q, "q", 1, dtype=np.float64)
        out = self._t.jacobian(q, _frames(frames), _text(frame, "frame"), *_asked(backend, precision, f32_in))
        return out[0] if single else out

    def __repr__(self):
        if self._r is None:
            return f"Robot('{self.name}', whole tree on a {self._t.base} base, nq={self.nq}, nv={self.nv})"
        return repr(self._r)

    def backend(self, backend="cpu", precision=None, dtype=np.float64):
        """What a call with these arguments runs on, e.g. ``'cpu (f32 avx2, 16 threads)'``."""
        name, gpu = _backend(backend)
        try:
            dtype = np.dtype(dtype)
        except TypeError:
            raise ValueError(f"dtype={dtype!r}: not a NumPy dtype") from None
        f32 = dtype.kind == "f" and dtype.itemsize == 4
        if self._r is None:
            return self._t.describe(*_asked(backend, precision, f32))
        return self._r.describe(name, gpu, _text(precision, "precision", optional=True), f32)

    def fk(self, q, jacobian=None, *, frames=None, backend="cpu", precision=None):
        """Tip poses of configurations ``q``, ``(N, dof)`` → ``(N, 4, 4)`` (``(dof,)`` → ``(4, 4)``),
        by the space product of exponentials. With ``frames`` (``"all"``, a link's name or a
        list of them), the world poses of those frames of the whole tree at configurations
        ``(N, nq)``: ``(N, F, 4, 4)``, computed once per configuration over the tree.

        With ``jacobian="space" | "body" | "world-aligned"``, also the Jacobians in that frame:
        returns ``(T, J)`` with ``J`` of shape ``(N, 6, dof)``, rows ``(ω, v)``.

        >>> import numpy as np, screwbatch as sb
        >>> arm = sb.Robot("panda")
        >>> T, J = arm.fk(np.zeros(7), jacobian="space")
        >>> J.shape, J[:, 0].tolist()   # joint 1 turns about the base z axis
        ((6, 7), [0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
        """
        if frames is not None:
            if jacobian is not None:
                raise ValueError("fk(frames=...) gives poses: call jacobian(q, frames=..., frame=...) for the Jacobians")
            q, f32_in, single = _prepare(q, "q", 1, dtype=np.float64)
            out = self._t.fk(q, _frames(frames), *_asked(backend, precision, f32_in))
            return out[0] if single else out
        q, _, single = _prepare(q, "q", 1, keep_float32=True)
        name, gpu = _backend(backend)
        precision = _text(precision, "precision", optional=True)
        if jacobian is None:
            out = self._chain().fk(q, name, gpu, precision)
            return out[0] if single else out
        t, j = self._chain().jacobian(q, _text(jacobian, "jacobian"), name, gpu, precision)
        return (t[0], j[0]) if single else (t, j)

    def _dynamics(self, algo, q, qd, x, gravity, backend, precision, x_name, fext=None):
        # On the chain, every input in q's dtype: float32 stays float32 (read and written as f32
        # where the backend computes in f32), anything else is float64. On the tree (a whole
        # tree, or external wrenches on its links), float64 on the f64 reference.
        tree = self._r is None or fext is not None
        if tree:
            q, f32_in, single = _prepare(q, "q", 1, dtype=np.float64)
        else:
            q, _, single = _prepare(q, "q", 1, keep_float32=True)
        width = self._t.nv if tree else q.shape[1]

        def like_q(v, name):
            if v is None:
                return np.zeros((q.shape[0], width), dtype=q.dtype)
            return _prepare(v, name, 1, dtype=q.dtype)[0]

        qd, x = like_q(qd, "qd"), like_q(x, x_name)
        g = self._gravity(gravity)
        name, gpu = _backend(backend)
        precision = _text(precision, "precision", optional=True)
        if tree:
            if fext is not None:
                fext = self._wrenches(fext, q.shape[0], single)
            out = self._t.dynamics(algo, q, qd, x, g, fext, *_asked(backend, precision, f32_in))
        else:
            out = self._r.dynamics(algo, q, qd, x, g, name, gpu, precision, self._strict)
        return out[0] if single else out

    @staticmethod
    def _gravity(gravity):
        """``gravity=`` as three finite floats; else a ``ValueError`` that names it."""
        try:
            g = np.asarray(gravity, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"gravity={gravity!r}: give 3 numbers (gx, gy, gz), m/s²") from None
        if g.shape != (3,):
            raise ValueError(f"gravity: {g.size} values, expected 3 (gx, gy, gz)")
        return [_real(v, "gravity") for v in g.tolist()]

    def _wrenches(self, fext, n, single):
        """``fext`` as ``(n, links, 6)`` float64: ``(N, links, 6)`` as it is, ``(links, 6)`` for a
        single configuration; any other shape a ``ValueError`` that gives it as it was passed."""
        try:
            a = np.asarray(fext)
        except (TypeError, ValueError) as e:
            raise ValueError(f"fext: not an array of numbers ({e})") from None
        links = len(self._t.frames)
        item = (links, 6)
        expected = f"(N, {links}, 6): one (m, f) per link of robot.frames, in its frame"
        if a.ndim not in (2, 3) or a.shape[-2:] != item:
            raise ValueError(f"fext: shape {a.shape}, expected {expected}")
        if a.ndim == 2 and not single:
            raise ValueError(
                f"fext: shape {a.shape} is one configuration's wrenches, but q has {n} rows: "
                f"give ({n}, {links}, 6), or np.broadcast_to(fext, ({n}, {links}, 6)) for the same on each")
        return _prepare(a, "fext", 2, dtype=np.float64)[0]

    def rnea(self, q, qd=None, qdd=None, *, fext=None, gravity=_STANDARD_GRAVITY, backend="cpu", precision=None):
        """Inverse dynamics: joint torques (forces at prismatic joints)
        ``τ = M(q) q̈ + C(q, q̇) q̇ + g(q) − Σ Jᵀ W_ext``, ``(N, dof)`` on the chain, ``(N, nv)`` on a
        whole tree (a free base's first six: the wrench it needs, ``(m, f)`` in the root frame);
        ``qd`` and ``qdd`` default to zero, ``gravity`` is in the base frame (m/s²). ``fext``,
        ``(N, links, 6)``: a wrench ``(m, f)`` on each link of ``frames``, in its own frame
        (it runs the whole tree).

        >>> import numpy as np, screwbatch as sb
        >>> arm = sb.Robot("ur5e")
        >>> tau = arm.rnea(np.zeros(6), gravity=(0, 0, 0))
        >>> float(np.abs(tau).max())  # at rest without gravity, nothing to hold
        0.0
        >>> free = sb.Robot("panda", base="free")
        >>> w = free.rnea(free.neutral())[:6]   # holding the whole robot up: its weight, in f_z
        >>> round(float(w[5]), 3), bool(np.abs(w[3:5]).max() < 1e-9)
        (171.203, True)
        """
        return self._dynamics("rnea", q, qd, qdd, gravity, backend, precision, "qdd", fext)

    def crba(self, q, *, backend="cpu", precision=None):
        """The joint-space mass matrices ``M(q)``, ``(N, dof, dof)`` (``(N, nv, nv)`` on a whole
        tree), symmetric positive definite."""
        return self._dynamics("crba", q, None, None, _STANDARD_GRAVITY, backend, precision, "qdd")

    def aba(self, q, qd=None, tau=None, *, fext=None, gravity=_STANDARD_GRAVITY, backend="cpu", precision=None):
        """Forward dynamics: accelerations ``q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q) + Σ Jᵀ W_ext)``,
        ``(N, dof)`` on the chain, ``(N, nv)`` on a whole tree; ``qd`` and ``tau`` default to
        zero; ``fext`` as for ``rnea``."""
        return self._dynamics("aba", q, qd, tau, gravity, backend, precision, "tau", fext)

    def _contact(self, Z, q, single):
        """``Z`` as ``(1 or N, k, 6)`` float64 for the batch ``q``: ``(k, 6)`` is one contact for
        every row, ``(N, k, 6)`` one per row."""
        z = _prepare(Z, "Z", 2, dtype=np.float64)[0]
        if single and z.shape[0] != 1:
            raise ValueError(f"Z: shape {np.shape(Z)}, expected (k, 6) for one configuration")
        return z

    def _tree_contacts(self, tool, Z, q, single):
        """``tool`` (a link, or a list of them) and ``Z`` (its basis, or a list of one per link)
        as the extension's lists of names and ``(1 or N, k, 6)`` bases."""
        if tool is None:
            raise ValueError(
                f"'{self.name}' is a whole tree: give tool=LINK (or a list of links), the link each "
                f"contact Z holds (leaves: {', '.join(self._t.leaves)})")
        if isinstance(tool, str):
            return [tool], [self._contact(Z, q, single)]
        if not isinstance(tool, (list, tuple)) or not all(isinstance(t, str) for t in tool):
            raise ValueError(f"tool={tool!r}: give a link's name or a list of them")
        if not isinstance(Z, (list, tuple)) or len(Z) != len(tool):
            raise ValueError(f"Z: give a list of {len(tool)} wrench bases, one per link of tool={list(tool)!r}")
        return list(tool), [self._contact(z, q, single) for z in Z]

    def constraint_projector(self, q, Z, *, tool=None, backend="cpu", precision=None):
        """The tool against an ideal contact (the text's section 2.3.3): ``Z`` is its wrench
        basis, ``(k, 6)`` for every configuration or ``(N, k, 6)`` one per configuration, ``k ≤
        6`` wrenches ``(m, f)`` in world-aligned axes at the tool's origin that span its forces;
        it allows the tool twists ``T`` with ``Z T = 0``. Returns ``(P, forces)``, each ``(N,
        dof, dof)``: ``P = 1 − M⁻¹ Aᵀ (A M⁻¹ Aᵀ)⁻¹ A`` with ``A = Z J`` takes a joint velocity
        to the nearest one in kinetic co-energy that keeps the contact (eq. 2.25), and
        ``forces = 1 − Pᵀ`` takes a joint force to the part the contact takes up. A singular
        contact (dependent wrenches, or an arm that cannot push on one there) is a ``ValueError``
        that names its row.

        On a whole tree (or with ``tool=``), ``tool`` names the link the contact holds, and a
        list of links takes a list of bases, one each (a quadruped's four feet): their
        constraints stack, ``A = [Z₁ J₁; Z₂ J₂; …]``, with each link's world-aligned Jacobian;
        ``P`` and ``forces`` are ``(N, nv, nv)``.

        >>> import numpy as np, screwbatch as sb
        >>> arm = sb.Robot("panda")
        >>> q = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8])
        >>> table = [[0, 0, 0, 0, 0, 1.0]]                   # a frictionless table: no motion along z
        >>> P, forces = arm.constraint_projector(q, table)
        >>> J = arm.jacobian(q, frame="world-aligned")
        >>> bool(abs((J @ P @ np.ones(7))[5]) < 1e-12)
        True
        """
        if tool is not None or self._r is None:
            q, f32_in, single = _prepare(q, "q", 1, dtype=np.float64)
            tools, zs = self._tree_contacts(tool, Z, q, single)
            p, forces = _screwbatch.tree_constraint_projector(self._t, q, tools, zs, *_asked(backend, precision, f32_in))
            return (p[0], forces[0]) if single else (p, forces)
        q, _, single = _prepare(q, "q", 1, keep_float32=True)
        z = self._contact(Z, q, single)
        name, gpu = _backend(backend)
        p, forces = _screwbatch.constraint_projector(
            self._chain(), q, z, name, gpu, _text(precision, "precision", optional=True))
        return (p[0], forces[0]) if single else (p, forces)

    def constrained_aba(self, q, qd, tau, Z, *, tool=None, gravity=_STANDARD_GRAVITY, backend="cpu", precision=None):
        """Forward dynamics with the tool against the ideal contact ``Z`` (as for
        ``constraint_projector``): ``(qdd, lam)``, ``(N, dof)`` and ``(N, k)``, with ``M q̈ + h =
        τ + Aᵀ λ`` and ``A q̈ + Z J̇ q̇ = 0`` (``A = Z J``). The contact pushes the tool with the
        wrench ``Zᵀ λ``. ``qd`` and ``tau`` may be None (zero). On a whole tree, ``tool`` names
        the held link (or links, each with its basis, as for ``constraint_projector``):
        ``(N, nv)`` and ``(N, Σk)``, the links' multipliers in order.

        >>> import numpy as np, screwbatch as sb
        >>> free = sb.Robot("panda", base="free")
        >>> weld = np.eye(6)                    # all six wrenches at the base link: welded there
        >>> a, lam = free.constrained_aba(free.neutral(), None, None, weld, tool="panda_link0")
        >>> a.shape, lam.shape, bool(np.abs(a[:6]).max() < 1e-9)   # the base does not move
        ((14,), (6,), True)

        >>> import numpy as np, screwbatch as sb
        >>> arm = sb.Robot("panda")
        >>> q = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8])
        >>> qdd, lam = arm.constrained_aba(q, None, None, [[0, 0, 0, 0, 0, 1.0]])
        >>> J = arm.jacobian(q, frame="world-aligned")
        >>> bool(abs((J @ qdd)[5]) < 1e-9), bool(lam[0] > 0)   # on the table, which holds it up
        (True, True)
        """
        if tool is not None or self._r is None:
            q, f32_in, single = _prepare(q, "q", 1, dtype=np.float64)
            tools, zs = self._tree_contacts(tool, Z, q, single)

            def zeros_or(v, name):
                if v is None:
                    return np.zeros((q.shape[0], self._t.nv))
                return _prepare(v, name, 1, dtype=np.float64)[0]

            v, f = zeros_or(qd, "qd"), zeros_or(tau, "tau")
            a, lam = _screwbatch.tree_constrained_aba(
                self._t, q, v, f, tools, zs, self._gravity(gravity), *_asked(backend, precision, f32_in))
            return (a[0], lam[0]) if single else (a, lam)
        q, _, single = _prepare(q, "q", 1, keep_float32=True)
        z = self._contact(Z, q, single)

        def like_q(v, name):
            if v is None:
                return np.zeros_like(q)
            return _prepare(v, name, 1, dtype=q.dtype)[0]

        qd, tau = like_q(qd, "qd"), like_q(tau, "tau")
        g = self._gravity(gravity)
        name, gpu = _backend(backend)
        qdd, lam = _screwbatch.constrained_aba(
            self._chain(), q, qd, tau, z, g, name, gpu, _text(precision, "precision", optional=True), self._strict)
        return (qdd[0], lam[0]) if single else (qdd, lam)

    def ik(self, targets, seeds=_IK["seeds"], *, seed=_IK["seed"], frames=None, weights=None, polish=False,
           backend="cpu", precision=None):
        """Inverse kinematics of target poses ``(N, 4, 4)`` (or one ``(4, 4)``): per target, the
        first of ``seeds`` damped-least-squares solves from seeds uniform within the limits that
        converges (else the best). The same ``seed`` gives the same seeds on every backend.
        f32 reaches 5e-6 m and 5e-5 rad, f64 1e-10; ``polish=True`` refines f32 solutions in f64.

        Returns ``(q, status)``: ``q`` ``(N, dof)``, and ``status`` a dict of arrays
        ``converged``, ``iterations``, ``position_error`` (m), ``orientation_error`` (rad).

        With ``frames`` (a list of the tree's links), ``targets`` are ``(N, F, 4, 4)`` (or one
        ``(F, 4, 4)``), every frame's target of a row solved together on the whole tree (a free
        base is part of the solution), in the f64 reference: ``q`` is ``(N, nq)``, and the
        errors the worst over the frames. ``weights``, one ``(position, orientation)`` pair per
        frame (``(1, 0)``: its position only); by default every frame's whole pose.

        >>> import numpy as np, screwbatch as sb
        >>> arm = sb.Robot("ur5e")
        >>> goal = np.array([0.3, -1.2, 1.4, -0.6, 1.1, 0.2])
        >>> q, status = arm.ik(arm.fk(goal), seeds=8)
        >>> bool(status["converged"]), bool(np.allclose(arm.fk(q), arm.fk(goal), atol=1e-9))
        (True, True)
        """
        if frames is not None or self._r is None:
            if frames is None:
                raise ValueError(f"'{self.name}' is a whole tree: name the frames=[...] to solve for")
            t, _, single = _prepare(targets, "targets", 3, dtype=np.float64)
            if weights is not None:
                weights = _weights(weights)
            out = self._t.ik(t, _frames(frames), _count(seeds, "seeds"), _count(seed, "seed"), weights)
            q = out.pop("q")
            if single:
                return q[0], {k: v[0] for k, v in out.items()}
            return q, out
        t, _, single = _prepare(targets, "targets", 2, keep_float32=True)
        seeds, seed, polish = _count(seeds, "seeds"), _count(seed, "seed"), _flag(polish, "polish")
        name, gpu = _backend(backend)
        out = self._chain().ik(t, seeds, seed, polish, name, gpu, _text(precision, "precision", optional=True))
        q = out.pop("q")
        if single:
            return q[0], {k: v[0] for k, v in out.items()}
        return q, out


def _stiffness(k, name):
    """A 3x3 stiffness as the nine row-major floats the extension takes (a scalar ``k`` is
    ``k·I``); else a ``ValueError`` that names it."""
    try:
        a = np.asarray(k, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: not an array of numbers ({e})") from None
    if a.ndim == 0:
        a = a * np.eye(3)
    if a.shape != (3, 3):
        raise ValueError(f"{name}: shape {a.shape}, expected (3, 3) or a scalar")
    return [float(x) for x in a.ravel()]


class Spring:
    """The geometric spatial spring of the text's section 3.3.1 between body i and body j, at
    rest where their frames coincide: rotational, translational and coupling stiffnesses
    ``K_o`` (N·m/rad), ``K_t`` (N/m) and ``K_c`` (N/rad), symmetric 3x3s (or scalars, times
    the identity), the blocks of its 6x6 stiffness at rest. Near rest it stores
    ``½ (θ, p)ᵀ [[K_o, K_c], [K_c, K_t]] (θ, p)``; a pure ``K_t = k I`` is Hooke's ``½ k |p|²``
    at any pose, a pure ``K_o = k I`` stores ``k (1 − cos θ)``.

    ``energy(H)`` and ``wrench(H)`` take the relative poses ``H = H_i^j`` of body i in body j,
    ``(N, 4, 4)`` (or one ``(4, 4)``), and give ``(N,)`` and ``(N, 6)``: the wrench of eq.
    (3.15) that the spring applies to body i, in frame i, ``(m, f)`` order. ``backend`` and
    ``precision`` as on ``Robot``; results in the input's dtype.

    >>> import numpy as np, screwbatch as sb
    >>> s = sb.Spring(K_o=2.0, K_t=100.0, K_c=0.0)
    >>> H = np.eye(4); H[0, 3] = 0.1                      # body i 10 cm along j's x
    >>> round(float(s.energy(H)), 9), (np.round(s.wrench(H), 9) + 0.0).tolist()
    (0.5, [0.0, 0.0, 0.0, -10.0, 0.0, 0.0])
    """

    def __init__(self, K_o, K_t, K_c=0.0):
        self._s = _screwbatch.Spring(_stiffness(K_o, "K_o"), _stiffness(K_t, "K_t"), _stiffness(K_c, "K_c"))

    def _evaluate(self, H, backend, precision):
        h, _, single = _prepare(H, "poses", 2, keep_float32=True)
        name, gpu = _backend(backend)
        energy, wrench = self._s.evaluate(h, name, gpu, _text(precision, "precision", optional=True))
        return (energy[0], wrench[0]) if single else (energy, wrench)

    def energy(self, H, *, backend="cpu", precision=None):
        """The potential energy ``V(H)`` (J) at each relative pose: ``(N,)``, or a scalar for one
        ``(4, 4)``."""
        return self._evaluate(H, backend, precision)[0]

    def wrench(self, H, *, backend="cpu", precision=None):
        """The wrench (eq. 3.15) on body i, in frame i, ``(m, f)``: ``(N, 6)``, or ``(6,)`` for one
        ``(4, 4)``."""
        return self._evaluate(H, backend, precision)[1]

    def evaluate(self, H, *, backend="cpu", precision=None):
        """``(energy, wrench)`` in one pass."""
        return self._evaluate(H, backend, precision)


def _per_item(value, name, n):
    """A controller parameter as ``(n,)`` float64: a scalar for every item, or one per item."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={value!r}: give a number or one per item") from None
    if a.ndim == 0:
        return np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{name}: shape {a.shape}, expected a number or ({n},), one per item")
    return a


def ipc(robot, q0, *, k_tip=500.0, k_tip_rot=20.0, k_v=200.0, k_v_rot=None, damping=10.0, mass=1.0,
        joint_damping=0.5, tips=None, squeeze=0.0, x_v=None, x_v_twist=None, steps=2000, dt=1e-3,
        record_every=1):
    """The intrinsically passive controller of the text's section 3.3.4 on ``robot`` (a
    ``screwbatch.Robot`` on a fixed base), for a batch of items: a virtual object of ``mass`` with
    a damper ``damping`` on it, a spatial spring from it to each fingertip (``k_tip`` N/m,
    ``k_tip_rot`` N·m/rad), and a spring from it to the supervisor's frame ``x_v`` (``k_v``,
    ``k_v_rot``, by default ``k_tip_rot``). The springs drive the joints, ``τ = −J_rᵀ w_r``; the
    robot's weight is taken as compensated, and ``joint_damping`` is friction on every joint.

    ``q0`` is ``(N, dof)`` (a chain's coordinates, or ``(N, nq)`` for a whole tree), each item
    starting at rest. Every gain is a number or one value per item. ``tips``: the fingertip
    frames, by default the chain's tip or the tree's leaves. The object starts at the
    fingertips' centroid, turned as the first; each fingertip's spring rests there, drawn
    ``squeeze`` of the way (0 to below 1) towards the centre so that the fingers close.
    ``x_v`` ``(4, 4)`` or ``(N, 4, 4)`` in the world (by default the object's start: the grasp
    held still), moving at the body twist ``x_v_twist`` ``(6,)`` or ``(N, 6)``.

    Returns a dict: ``time`` ``(R,)`` and, by records and items ``(R, N)``, ``energy`` (the
    total), ``robot_energy``, ``controller_energy``, ``dissipated`` and ``supervisor_work``, with
    ``R = steps + 1`` for ``record_every=1``; per item, ``q`` (final), ``tips`` and
    ``tip_targets`` ``(N, F, 4, 4)`` (where each fingertip is, and where its spring pulls it),
    ``largest_rise`` (the total energy's largest rise between records, beyond the supervisor's
    work), ``passive`` (that rise within the integrator's error) and ``settled`` (joints within
    1e-2 rad/s of rest). Runs on the f64 reference, every core.

    >>> import numpy as np, screwbatch as sb
    >>> arm = sb.Robot("panda")
    >>> q0 = np.tile([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8], (3, 1))
    >>> goal = arm.fk(q0[0]); goal[:3, 3] += [0.05, -0.05, 0.0]           # 7 cm away
    >>> run = sb.ipc(arm, q0, x_v=goal, damping=[40.0, 80.0, 120.0], steps=3000)
    >>> run["energy"].shape, bool(run["passive"].all()), bool(run["settled"].all())
    ((3001, 3), True, True)
    >>> bool(np.abs(run["tips"][:, 0, :3, 3] - goal[:3, 3]).max() < 1e-3)
    True
    """
    if not isinstance(robot, Robot):
        raise ValueError(f"robot={robot!r}: give a screwbatch.Robot")
    chain = robot._r is not None
    q = _prepare(q0, "q0", 1, dtype=np.float64)[0]
    n = q.shape[0]
    if chain:
        names = robot.q_names
        columns = [names.index(j) for j in robot.joint_names]
        if q.shape[1] != len(columns):
            raise ValueError(f"q0: shape {q.shape}, expected (N, {len(columns)}): the chain's coordinates")
        full = np.tile(robot.neutral(), (n, 1))
        full[:, columns] = q
        q = np.ascontiguousarray(full)
    if tips is None:
        tips = [robot.tip] if chain else list(robot._t.leaves)
    elif isinstance(tips, str):
        tips = [tips]
    tips = [_text(t, "tips") for t in tips]
    k_v_rot = k_tip_rot if k_v_rot is None else k_v_rot
    named = [("k_tip", k_tip), ("k_tip_rot", k_tip_rot), ("k_v", k_v), ("k_v_rot", k_v_rot),
             ("damping", damping), ("mass", mass), ("joint_damping", joint_damping)]
    gains = np.ascontiguousarray(np.stack([_per_item(v, k, n) for k, v in named], axis=1))
    if x_v is not None:
        x_v = _prepare(x_v, "x_v", 2, dtype=np.float64)[0]
        x_v = np.ascontiguousarray(np.broadcast_to(x_v, (n, 4, 4)) if x_v.shape[0] == 1 else x_v)
        if x_v_twist is not None:
            t = _prepare(x_v_twist, "x_v_twist", 1, dtype=np.float64)[0]
            x_v_twist = np.ascontiguousarray(np.broadcast_to(t, (n, 6)) if t.shape[0] == 1 else t)
    elif x_v_twist is not None:
        raise ValueError("x_v_twist: give x_v, the frame it moves from")
    out = _screwbatch.ipc(robot._t, tips, q, gains, _real(squeeze, "squeeze"), x_v, x_v_twist,
                          _real(dt, "dt"), _count(steps, "steps"), _count(record_every, "record_every"))
    if chain:
        out["q"] = out["q"][:, columns]
    return out


def workspace(
    robot,
    samples=_WORKSPACE["samples"],
    voxel=_WORKSPACE["voxel"],
    *,
    seed=_WORKSPACE["seed"],
    sampler=_WORKSPACE["sampler"],
    sigma_threshold=_WORKSPACE["sigma_threshold"],
    save_samples=False,
    backend=None,
    precision=None,
    refine=True,
    tolerance=_WORKSPACE["tolerance"],
    max_samples=None,
    shard=None,
):
    """The workspace study of ``screwbatch workspace``: ``samples`` configurations uniform
    within the limits (``sampler="random"`` or ``"sobol"``), their tips binned in cubic voxels
    of ``voxel`` metres, with the manipulability of the world-aligned Jacobian per voxel.

    With ``refine=True`` (the default) the boundary is then refined: configurations near those
    whose tip landed in a boundary voxel, perturbed within the limits, in rounds until the volume
    changes by less than ``tolerance`` between rounds or ``max_samples`` (default twice
    ``samples``) are spent. Refinement samples feed only the occupancy and the per-voxel maxima;
    counts, densities and percentiles stay the uniform samples'. ``summary["refinement"]`` holds
    the uniform-only volume, the rounds and whether it converged.

    ``backend=None`` is the command line's default: the GPU, else the fast CPU path (with a
    warning); ``precision="f64"`` runs the f64 reference on the CPU.

    ``shard=(k, n)`` runs the k-th of n equal ranges of the samples, as ``screwbatch workspace
    --shard k/n``: on n workers (processes, machines, Ray tasks), whose results
    ``merge_workspace`` joins; with ``refine=False`` into the single run's, bit for bit. A
    refined shard refines its own samples' boundary within its share of ``max_samples``.

    Returns a dict: ``summary`` (the CLI's summary.json: volume and its convergence, bounding
    box, reach, manipulability percentiles, near-singular fraction, wall time), ``voxels`` (one
    row per occupied voxel, columns ``voxel_columns``), the grid (``origin``, ``voxel``,
    ``dims``), and the maps ``counts`` and ``max_manipulability`` of shape ``dims``, indexed
    ``[ix, iy, iz]``; with ``save_samples=True`` also ``samples`` (columns ``sample_columns``).

    >>> import screwbatch as sb
    >>> ws = sb.workspace(sb.Robot("ur5e"), samples=20_000, voxel=0.1, backend="cpu")
    >>> ws["summary"]["samples"], ws["counts"].shape == tuple(ws["dims"])
    (20000, True)
    >>> r = ws["summary"]["refinement"]
    >>> ws["summary"]["reachable_volume_m3"] >= r["uniform_volume_m3"], r["converged"]
    (True, True)
    >>> int(ws["counts"].sum()) + ws["summary"]["samples_outside_grid"]
    20000
    """
    name, gpu = (None, None) if backend is None else _backend(backend)
    if shard is not None:
        try:
            k, n = shard
        except (TypeError, ValueError):
            raise ValueError(f"shard={shard!r}: give (k, n), the k-th (1 to n) of n ranges") from None
        shard = (_count(k, "shard", _U32), _count(n, "shard", _U32))
    return _screwbatch.workspace(
        _robot(robot), _count(samples, "samples"), _real(voxel, "voxel"), _count(seed, "seed"),
        _text(sampler, "sampler"), _real(sigma_threshold, "sigma_threshold"),
        _flag(save_samples, "save_samples"), name, gpu, _text(precision, "precision", optional=True),
        _flag(refine, "refine"), _real(tolerance, "tolerance"),
        None if max_samples is None else _count(max_samples, "max_samples"), shard,
    )


def _summary_at(summary, name, keys):
    """The value at ``keys`` (a path into a shard's summary dict), or a ``ValueError`` that
    names the part and the key."""
    value = summary
    for k in keys:
        if not isinstance(value, dict) or k not in value:
            raise ValueError(f"{name}: its summary has no {'.'.join(keys)}: not a workspace study's shard")
        value = value[k]
    return value


def _shard_array(part, key, dtype, name):
    """``part[key]`` as a contiguous array of ``dtype``, or a ``ValueError`` that names it."""
    try:
        return np.ascontiguousarray(part[key], dtype=dtype)
    except (KeyError, TypeError, ValueError) as e:
        raise ValueError(f"{name}: {key}: not the study's array of {np.dtype(dtype).name} ({e})") from None


def merge_workspace(parts):
    """The shards of one workspace study (``workspace(..., shard=(k, n))`` for k = 1..n) merged,
    as ``screwbatch merge`` does: counts, fixed-point manipulability sums and the histogram add,
    maxima and the bounding box take the extremes, and the measures are read again, so that the
    shards of a uniform study (``refine=False``) merge into ``workspace(..., refine=False)``'s
    result bit for bit (but ``wall_s``: the summary says ``backend: "merged"`` and lists the
    shards in ``merged_from``). Refined shards' occupancy is the union of theirs, and
    ``summary["refinement"]["shards"]`` holds each shard's rounds. The shards may come in any
    order; each must be there once.

    The parts are plain dicts of NumPy arrays and JSON values, so that they travel between
    processes as they are (pickled by ``multiprocessing``, Ray or Dask).

    >>> import screwbatch as sb
    >>> arm = sb.Robot("ur5e")
    >>> run = lambda **k: sb.workspace(arm, samples=9_000, voxel=0.1, backend="cpu", refine=False, **k)
    >>> merged = sb.merge_workspace([run(shard=(k, 3)) for k in (3, 1, 2)])
    >>> single = run()
    >>> bool((merged["voxels"] == single["voxels"]).all()), merged["summary"]["reachable_volume_m3"] == single["summary"]["reachable_volume_m3"]
    (True, True)
    """
    try:
        parts = list(parts)
    except TypeError:
        raise ValueError(f"merge_workspace: parts={parts!r}: give a list of the study's shards") from None
    if not parts:
        raise ValueError("merge_workspace: no parts; give every shard of one study")
    # The dicts as the library takes its shards; every check of the merge is the library's
    # (`studies::workspace::merge`), the command line's too.
    shards = []
    for i, p in enumerate(parts):
        name = f"part {i}"
        s = p.get("summary", {}) if isinstance(p, dict) else None
        if not isinstance(s, dict) or "voxel_sums" not in p or s.get("shard") is None:
            raise ValueError(f"{name}: not a shard: merge the results of workspace(..., shard=(k, n))")
        at = lambda *keys: _summary_at(s, name, keys)  # noqa: E731
        study = (at("robot"), at("tip"), at("dof"), at("sampler"), at("seed"),
                 (at("grid", "origin"), at("grid", "voxel"), at("grid", "dims")))
        shard = tuple(at("shard", k) for k in ("index", "count", "of_samples", "first", "end"))
        arrays = (_shard_array(p, "voxels", np.float64, name), _shard_array(p, "voxel_sums", np.uint64, name),
                  _shard_array(p, "histogram", np.uint64, name))
        extremes = (at("bounding_box", "min"), at("bounding_box", "max"), at("reach_min_m"), at("reach_max_m"),
                    at("near_singular", "count"), at("samples_outside_grid"))
        refinement = None if s.get("refinement") is None else json.dumps(s["refinement"])
        shards.append((name, study, shard, (at("backend"), at("adapter"), at("wall_s")),
                       (at("near_singular", "sigma_min_below"), at("manipulability", "histogram_max")),
                       arrays, extremes, refinement))
    return _screwbatch.merge_workspace(shards)


def place(map, tasks, *, area=None, step=None, yaws=12, z=0.0, candidates=None, best=10, backend=None,
          verify=None, robot=None, seeds=_IK["seeds"], tolerance=(1e-3, 1e-2), workspace=None):
    """Where to put the robot's base so that its capability map reaches ``tasks``, the tool's
    poses in the world ``(M, 4, 4)``: ``screwbatch place``. From a candidate base ``B`` a task
    ``T`` lands in the map at ``B⁻¹ T``, and counts as reached where that pose's orientation
    cell is (as ``screwbatch reach`` reads it).

    ``map`` is a capability map: its folder (a path), or the dict that ``capability()``
    returns. The candidates are ``candidates`` (base poses in the world, ``(C, 4, 4)``), or a
    grid in the world's xy plane: ``area=(x0, x1, y0, y1)`` (default: the tasks' box widened by
    the map's reach), every ``step`` metres (default: the map's voxel), ``yaws`` turns about z
    from 0, at height ``z``. ``backend`` as ``capability()``'s: the GPU's kernel, the fast
    path's f32 twin (``"cpu"``) or the f64 reference (``"cpu-ref"``).

    Returns a dict: ``summary`` (the CLI's summary.json, with the ``best`` candidates),
    ``scores`` (float64 ``(C, 6)``, columns ``columns``: the base's x, y and yaw, the fraction of
    the tasks reached, the mean and the least D), ``candidates`` (their poses), ``tasks``,
    ``best`` (their
    indices, best first) and, for a grid, ``best_over_yaw`` (the best fraction over the yaws at
    each position, ``(ny, nx)``).

    ``workspace`` (a workspace study of the same robot: its folder, or the dict of
    ``workspace()``) adds a seventh column, ``mean_manipulability``: the mean over the tasks of
    the largest manipulability in their voxels (0 off the study's).

    ``verify=K`` checks the map by IK, the truth: every task from each of the K best candidates,
    solved by the f64 reference from ``seeds`` seeds, counts where IK comes within ``tolerance``
    (metres, radians) of it. ``robot`` is the map's robot (by default the built-in the map names).
    Then ``summary["verified"]`` gives each candidate's two fractions and how the map and IK
    agree (``both``, ``map_only``, ``ik_only``, ``neither``), ``ik_solutions`` is IK's best
    joint solution of each ``(K, M, dof)`` and ``ik_solved`` ``(K, M)`` which came within it.

    >>> import numpy as np, screwbatch as sb
    >>> arm = sb.Robot("ur5e")
    >>> m = sb.capability(arm, samples=200_000, max_samples=200_000, voxel=0.1, orientations="48x8", backend="cpu")
    >>> T = arm.fk(np.random.default_rng(1).uniform(-3, 3, (50, 6)))
    >>> B = np.eye(4); B[:3, 3] = (1.0, 0.5, 0.0)          # the tasks as seen from a base at (1, 0.5)
    >>> p = sb.place(m, B @ T, candidates=np.stack([B, np.eye(4)]), backend="cpu")
    >>> p["scores"].shape, p["best"][0], bool(p["scores"][0, 3] > p["scores"][1, 3])
    ((2, 6), 0, True)
    """
    name, gpu = (None, None) if backend is None else _backend(backend)
    if isinstance(map, dict):
        try:
            parts = (json.dumps(map["summary"]), np.ascontiguousarray(map["reachability"], dtype=np.float64),
                     np.ascontiguousarray(map["bitsets"], dtype=np.uint32))
        except (KeyError, TypeError, ValueError) as e:
            raise ValueError(f"map: not the dict of capability() ({e})") from None
    elif isinstance(map, (str, os.PathLike)):
        parts = os.fspath(map)
    else:
        raise ValueError(f"map={map!r}: give a capability map's folder or the dict of capability()")
    t, _, _ = _prepare(tasks, "tasks", 2, dtype=np.float64)
    c = None if candidates is None else _prepare(candidates, "candidates", 2, dtype=np.float64)[0]
    if workspace is None or isinstance(workspace, (str, os.PathLike)):
        w = None if workspace is None else os.fspath(workspace)
    else:
        try:
            w = (json.dumps(workspace["summary"]), np.ascontiguousarray(workspace["voxels"], dtype=np.float64))
        except (KeyError, TypeError, ValueError) as e:
            raise ValueError(f"workspace: not the dict of workspace() ({e})") from None
    if area is not None:
        try:
            area = tuple(_real(a, "area") for a in area)
        except TypeError:
            raise ValueError(f"area={area!r}: give (x0, x1, y0, y1)") from None
        if len(area) != 4:
            raise ValueError(f"area={area!r}: give (x0, x1, y0, y1)")
    try:
        tolerance = (_real(tolerance[0], "tolerance"), _real(tolerance[1], "tolerance"))
    except (TypeError, IndexError):
        raise ValueError(f"tolerance={tolerance!r}: give (metres, radians)") from None
    return _screwbatch.place(
        parts, t, area, None if step is None else _real(step, "step"), _count(yaws, "yaws", 2**32 - 1),
        _real(z, "z"), c, _count(best, "best", 2**63), name, gpu,
        None if verify is None else _count(verify, "verify", 2**20),
        None if robot is None else _robot(robot), _count(seeds, "seeds", 2**16), tolerance, w,
    )


class View(str):
    """A study's 3D page (``view()``): the HTML text itself, which Jupyter shows inline."""

    def _repr_html_(self):
        import html

        return f'<iframe srcdoc="{html.escape(self, quote=True)}" style="width:100%;height:600px;border:0"></iframe>'

    def save(self, path):
        """Writes the page to ``path``."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self)


def view(result, *, robot=None):
    """The 3D view of ``screwbatch view``, as one self-contained HTML page (three.js inlined: no
    network): a workspace study's or a capability map's voxels as cubes coloured by a measure,
    with a colour bar, a threshold and a slicing plane; the robot's link frames at its home
    pose; a placement's candidates as arrows coloured by score, and its tasks.

    ``result`` is a study's folder (a path), or what ``workspace()``, ``capability()`` or
    ``place()`` returned. ``robot`` draws that robot's frames (by default the built-in the study
    names). Returns a ``View``: the page's text, shown inline in Jupyter; ``.save(path)`` writes
    it.

    >>> import screwbatch as sb
    >>> m = sb.capability(sb.Robot("ur5e"), samples=20_000, max_samples=20_000, voxel=0.2, backend="cpu")
    >>> page = sb.view(m)
    >>> page.startswith("<!doctype html>"), '"voxel-count"' in page
    (True, True)
    """
    r = None if robot is None else _robot(robot)
    if isinstance(result, (str, os.PathLike)):
        return View(_screwbatch.view(os.fspath(result), r))
    if not isinstance(result, dict) or not isinstance(result.get("summary"), dict):
        raise ValueError(f"view: result={type(result).__name__}: give a study's folder or the dict of "
                         "workspace(), capability() or place()")
    summary = json.dumps(result["summary"])
    try:
        if result["summary"].get("kind") == "placement":
            parts = ("placement", summary, np.ascontiguousarray(np.asarray(result["scores"])[:, 3:6], dtype=np.float64),
                     np.ascontiguousarray(result["candidates"], dtype=np.float64),
                     np.ascontiguousarray(result["tasks"], dtype=np.float64))
        elif "bitsets" in result:
            parts = ("capability", summary, np.ascontiguousarray(result["reachability"], dtype=np.float64),
                     np.ascontiguousarray(result["bitsets"], dtype=np.uint32))
        elif "voxels" in result:
            parts = ("workspace", summary, np.ascontiguousarray(result["voxels"], dtype=np.float64))
        else:
            raise KeyError("scores, bitsets or voxels")
    except (KeyError, TypeError, ValueError, IndexError) as e:
        raise ValueError(f"view: not the dict of workspace(), capability() or place() ({e})") from None
    return View(_screwbatch.view(parts, r))


def capability(
    robot,
    samples=_CAPABILITY["samples"],
    voxel=_CAPABILITY["voxel"],
    orientations=_CAPABILITY["orientations"],
    *,
    max_samples=None,
    tolerance=_CAPABILITY["tolerance"],
    seed=_CAPABILITY["seed"],
    backend=None,
    precision=None,
):
    """The capability map of ``screwbatch capability``: per voxel of ``voxel`` metres, which
    orientation cells the tool reaches, from uniform samples within the limits. A cell is the
    tool's z in a HEALPix pixel (``orientations="DIRSxROLLS"``: 12 nside² directions) times
    the roll of its x about it; D, the reachability index of a voxel, is the fraction of its
    cells reached. Where the last joint turns the tool about its own z (the Panda's, UR's, iiwa's
    flanges), each sample reaches the whole arc of rolls that joint sweeps. D is read at N/4,
    N/2 and N samples, then the samples double until its mean change is below ``tolerance`` or
    ``max_samples`` (default 16 N) would be passed.

    ``backend=None`` is the command line's default: the GPU, else the fast CPU path (with a
    warning); ``precision="f64"`` runs the f64 reference on the CPU.

    Returns a dict: ``summary`` (the CLI's summary.json: the grid, the cell definition, D and
    its convergence, wall time), ``reachability`` (one row per reached voxel, columns
    ``columns``: grid index, ``ix, iy, iz``, centre, D, direction coverage, samples),
    ``bitsets`` (uint32, row k the cells reached in row k's voxel), and ``index`` (D on the
    grid, shape ``dims``, indexed ``[ix, iy, iz]``).

    >>> import screwbatch as sb
    >>> m = sb.capability(sb.Robot("ur5e"), samples=40_000, max_samples=40_000, voxel=0.1, backend="cpu")
    >>> m["summary"]["orientations"]["cells"], m["bitsets"].shape[1]
    (2304, 72)
    >>> len(m["summary"]["convergence"]), 0 < m["summary"]["mean_index"] < 1
    (3, True)
    """
    name, gpu = (None, None) if backend is None else _backend(backend)
    return _screwbatch.capability(
        _robot(robot), _count(samples, "samples"),
        None if max_samples is None else _count(max_samples, "max_samples"), _real(tolerance, "tolerance"),
        _real(voxel, "voxel"), _text(orientations, "orientations"), _count(seed, "seed"), name, gpu,
        _text(precision, "precision", optional=True),
    )
