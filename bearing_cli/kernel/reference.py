"""The kernel's parameters passed by reference (compiled code): ``params_ref`` and ``deref``.

numba passes a tuple by value and flattened: every array of ``parameters.KernelParams`` as
its meminfo, parent, size, item size, data pointer, shape and strides, ~470 words copied
into the argument area of every call that takes it. A compiled caller instead takes
``ref = params_ref(p)`` once (a pointer to one copy in its own frame) and passes that one
word; the callee reads what it needs with ``deref(ref)`` where it needs it. In plain Python
both are the identity, so the same functions run uncompiled (``kernel.uncompiled_rhs``)
and take ``p`` itself from Python callers.
"""

from __future__ import annotations

from numba.core import cgutils, types
from numba.extending import intrinsic, overload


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
