"""The kernel's parameters and arrays passed by reference (compiled code): ``params_ref``
and ``deref``, ``array_ref`` and ``array_at``.

numba passes a tuple by value and flattened: every array of ``parameters.KernelParams`` as
its meminfo, parent, size, item size, data pointer, shape and strides, ~470 words copied
into the argument area of every call that takes it. A compiled caller instead takes
``ref = params_ref(p)`` once (a pointer to one copy in its own frame) and passes that one
word; the callee reads what it needs with ``deref(ref)`` where it needs it. In plain Python
both are the identity, so the same functions run uncompiled (``kernel.uncompiled_rhs``)
and take ``p`` itself from Python callers.

The arrays of a call go the same way for the same reason: numba passes each as seven words
(its meminfo, parent, size, item size, data pointer, shape and strides; nine for the 2-D
``work``), 23 for ``rhs_ref``'s three, of which the kernel reads the data pointers and two
lengths. ``rhs_ref`` (inlined into its callers) hands the kernel ``array_ref(a)``, the data
pointer, and the kernel rebuilds the array it describes with ``array_at``.
"""

from __future__ import annotations

from numba.core import cgutils, types
from numba.extending import intrinsic, lower_builtin, overload, type_callable


def params_ref(p):
    """``p`` (``KernelParams``) by reference, for ``rhs_ref``: in compiled code a pointer to
    a copy of ``p`` in the caller's frame, so take it once, before the loop that calls
    ``rhs_ref``; in plain Python ``p`` itself. numba passes a tuple flattened, each array as
    its pointers, shape and strides: ~470 words copied into every call of ``rhs(..., p,
    ...)`` (~520 instructions, a tenth of a 12 kHz step), one word into ``rhs_ref``'s."""
    return p


def deref(ref):
    """The ``KernelParams`` that ``ref`` (``params_ref``) points to, or ``ref`` itself when it
    is the parameters (a Python caller's ``p``). In compiled code a load of just the fields
    the caller then reads, at the point of the call: take it where the fields are used, not
    once at the top of a long function (there they stay live throughout, and are spilled)."""
    return ref


@intrinsic
def _address_of(typingctx, value):
    """A pointer to a copy of ``value`` in the calling function's stack frame."""

    def codegen(context, builder, signature, args):
        model = context.data_model_manager[value]
        slot = cgutils.alloca_once(builder, model.get_data_type())  # in the entry block
        builder.store(model.as_data(builder, args[0]), slot)
        return slot

    return types.CPointer(value)(value), codegen


@intrinsic
def _load(typingctx, ref):
    """The value ``ref`` points to (``_address_of``)."""

    def codegen(context, builder, signature, args):
        return context.data_model_manager[ref.dtype].load_from_data_pointer(builder, args[0])

    return ref.dtype(ref), codegen


# inlined: the copy has to live in the caller's frame, not in a callee's that returns
@overload(params_ref, inline="always")
def _params_ref_compiled(p):
    return lambda p: _address_of(p)


@overload(deref, inline="always")
def _deref_compiled(ref):
    if isinstance(ref, types.CPointer):
        return lambda ref: _load(ref)
    return lambda ref: ref  # rhs_ref called from Python, with params_ref(p) = p


def array_ref(a):
    """The C-contiguous array ``a`` as one word, for ``array_at``: in compiled code the
    pointer to its first element (other layouts are refused when typed), in plain Python
    ``a`` itself. ``a`` must outlive the arrays ``array_at`` rebuilds from it (they do not
    own its memory)."""
    return a


def array_at(ref, shape):
    """The C-contiguous array of ``shape`` (a length or a tuple of them) whose data ``ref``
    points to (``array_ref``); in plain Python ``ref`` itself, the array."""
    return ref


@intrinsic
def _data_pointer(typingctx, a):
    """The pointer to ``a``'s first element."""
    if not (isinstance(a, types.Array) and a.layout == "C"):
        return None

    def codegen(context, builder, signature, args):
        return context.make_array(a)(context, builder, args[0]).data

    return types.CPointer(a.dtype)(a), codegen


@overload(array_ref, inline="always")
def _array_ref_compiled(a):
    return lambda a: _data_pointer(a)


# ``array_at`` is typed and lowered in place: an ``overload`` is compiled as a function of
# its own, and numba refuses one that returns a new array without reference counting
@type_callable(array_at)
def _type_array_at(context):
    def typer(ref, shape):
        if not isinstance(ref, types.CPointer):
            return None
        if isinstance(shape, types.Integer):
            return types.Array(ref.dtype, 1, "C")
        if isinstance(shape, types.UniTuple) and isinstance(shape.dtype, types.Integer):
            return types.Array(ref.dtype, shape.count, "C")
        return None

    return typer


@lower_builtin(array_at, types.CPointer, types.Integer)
@lower_builtin(array_at, types.CPointer, types.UniTuple)
def _lower_array_at(context, builder, signature, args):
    """The array struct over the data: shape and C-order strides, no owner (the kernel
    runs without reference counting, and the caller's array keeps the memory alive)."""
    array_type = signature.return_type
    shape_type = signature.args[1]
    if isinstance(shape_type, types.Integer):
        shape = [context.cast(builder, args[1], shape_type, types.intp)]
    else:
        shape = [
            context.cast(builder, n, shape_type.dtype, types.intp)
            for n in cgutils.unpack_tuple(builder, args[1])
        ]
    itemsize = context.get_abi_sizeof(context.get_data_type(array_type.dtype))
    strides = []
    step = context.get_constant(types.intp, itemsize)
    for n in reversed(shape):
        strides.insert(0, step)
        step = builder.mul(step, n)
    array = context.make_array(array_type)(context, builder)
    context.populate_array(
        array,
        data=args[0],
        shape=shape,
        strides=strides,
        itemsize=context.get_constant(types.intp, itemsize),
        meminfo=None,
    )
    return array._getvalue()
