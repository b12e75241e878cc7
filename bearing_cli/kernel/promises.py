"""What the compiled code promises LLVM, so that its loops vectorise without run-time
overlap tests (``lane_count``, ``DisjointArrays``) and its views of the state need no
bounds arithmetic (``segment``).

LLVM guards a vectorised loop with tests that the memory it writes does not overlap the
memory it reads, wherever it cannot prove that at compile time (docs/speed.md, sessions 10
and 11). Two kinds arise here:

* *Rows of one array.* numba's C-contiguous rows of ``work`` lie ``work.shape[1]`` doubles
  apart, a run-time value; each pair of rows a loop writes and reads gets a test of
  ``(r_b - r_a) n`` against the vector width, undecidable while ``n`` might be 0 or the
  product might wrap around. ``lane_count(work)`` is ``work.shape[1]`` with the promise
  ``MIN_LANES <= n <= MAX_LANES`` (``llvm.assume``), which decides every such test.
* *Different arrays* (the integrator's stages, the balls' blocks and velocities): numba
  cannot tell they are distinct allocations. A function compiled with
  ``pipeline_class=DisjointArrays`` declares its array arguments ``noalias`` (numba's own
  ``noalias`` flag, which its parallel loops use): the memory reached through one argument
  is reached through no other pointer while it runs. Its callers must pass arrays that do
  not overlap. (On ``rhs_ref`` it cost 3 %: LLVM then turned the kernel's short copy loops
  into calls of ``memcpy``.)

A third kind is numba's own slicing: ``y[start:stop]`` with a run-time ``start`` wraps a
negative start and clamps both ends to the array, some ten instructions a slice, and the
kernel takes a dozen (the rings' and the balls' blocks of the state and its derivative) at
every evaluation. ``segment(y, start, length)`` is the same view built directly, with the
promise that it lies within the array (the state's layout makes it so).

None of them changes a loop's arithmetic, so the results are the same bits.
"""

from __future__ import annotations

from numba.core import cgutils, types
from numba.core.compiler import CompilerBase, DefaultPassBuilder
from numba.core.imputils import impl_ret_borrowed
from numba.extending import intrinsic, lower_builtin, overload, type_callable

# ``layout.work_lanes`` pads the balls to whole vectors of 4 (AVX2) or 8 doubles, so there
# are at least 4 lanes: a row distance is then never below one vector
MIN_LANES = 4
# far above any bearing's ball count, small enough that no row offset can overflow
MAX_LANES = 1 << 16


def lane_count(work):
    """The lanes of ``work`` (``work.shape[1]``); in compiled code with the promise to LLVM
    that it lies in ``MIN_LANES .. MAX_LANES`` (``kernel.new_workspace`` checks it)."""
    return work.shape[1]


@intrinsic
def _bounded_columns(typingctx, array):
    """``array.shape[1]``, with ``llvm.assume(MIN_LANES <= shape[1] <= MAX_LANES)``."""

    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        n = cgutils.unpack_tuple(builder, ary.shape)[1]
        builder.assume(builder.icmp_unsigned(">=", n, n.type(MIN_LANES)))
        builder.assume(builder.icmp_unsigned("<=", n, n.type(MAX_LANES)))
        return n

    return types.intp(array), codegen


@overload(lane_count, inline="always")
def _lane_count_compiled(work):
    return lambda work: _bounded_columns(work)


def segment(array, start, length):
    """``array[start : start + length]`` (a view); in compiled code built directly, without
    numba's wrapping of a negative ``start`` and clamping to the array's ends, so the
    caller promises ``0 <= start`` and ``start + length <= array.shape[0]``."""
    return array[start : start + length]


# ``segment`` is typed and lowered in place (not an ``overload``, which numba would compile
# as a function of its own, and refuses one returning a view without reference counting)
@type_callable(segment)
def _type_segment(context):
    def typer(array, start, length):
        contiguous = isinstance(array, types.Array) and array.ndim == 1 and array.layout == "C"
        if contiguous and isinstance(start, types.Integer) and isinstance(length, types.Integer):
            return array

    return typer


@lower_builtin(segment, types.Array, types.Integer, types.Integer)
def _lower_segment(context, builder, signature, args):
    """The view: ``array``'s data pointer advanced by ``start`` elements, the shape
    ``length``, ``array``'s memory and owner."""
    array_type = signature.args[0]
    ary = context.make_array(array_type)(context, builder, args[0])
    first = context.cast(builder, args[1], signature.args[1], types.intp)
    n = context.cast(builder, args[2], signature.args[2], types.intp)
    view = context.make_array(array_type)(context, builder)
    context.populate_array(
        view,
        data=builder.gep(ary.data, [first], inbounds=True),
        shape=[n],
        strides=[ary.itemsize],
        itemsize=ary.itemsize,
        meminfo=ary.meminfo,
        parent=ary.parent,
    )
    # a view of the argument: a borrowed reference, as numba's own slices return
    return impl_ret_borrowed(context, builder, array_type, view._getvalue())


class DisjointArrays(CompilerBase):
    """numba's nopython pipeline with its ``noalias`` flag set: every pointer argument of
    the compiled function (each array's data) is ``noalias``, so LLVM need not test the
    arrays for overlap. For ``njit(pipeline_class=DisjointArrays)``."""

    def define_pipelines(self):
        self.state.flags.noalias = True
        return [DefaultPassBuilder.define_nopython_pipeline(self.state)]
