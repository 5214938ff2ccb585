"""Instruction counts of a fragment shader: a cost that does not depend on the machine or its load.

The full source VTK compiles (``#version 150`` raised to 330, which glslang needs for OpenGL
SPIR-V) goes through ``glslangValidator -G --aml --amb`` (Debian's ``glslang-tools``) and
``spirv-opt -O`` (``spirv-tools``: inlining, constant folding, dead code removed), and the
instructions of ``spirv-dis``'s listing are counted by class (:func:`classify`):

``arithmetic``
    floating-point and integer arithmetic, comparisons, selects, conversions, ``OpDot``, the
    matrix and vector products, and the GLSL built-ins that are neither transcendental nor
    texture (``FMax``, ``FClamp``, ``FMix``, ``Reflect``, ``Cross``...);
``transcendental``
    the GLSL built-ins a GPU runs on its special function units: ``Exp``, ``Exp2``, ``Log``,
    ``Log2``, ``Pow``, ``Sqrt``, ``InverseSqrt``, the trigonometric functions, and
    ``Normalize``, ``Length``, ``Distance`` (each an inverse square root or square root);
``texture``
    image reads (``OpImageSample*``, ``OpImageFetch``, ``OpImageGather``, ...);
``control``
    branches, kills, returns and calls (``OpBranch``, ``OpBranchConditional``, ``OpSwitch``,
    ``OpKill``, ``OpReturn``, ``OpFunctionCall``...).

Declarations (``OpDecorate``, ``OpName``, ``OpType*``, ``OpConstant*``, ``OpVariable``...),
labels and structured-control markers (``OpSelectionMerge``, ``OpLoopMerge``) are not work and
are left out; so is data movement (``OpLoad``, ``OpStore``, ``OpAccessChain``,
``OpComposite*``, ``OpVectorShuffle``, ``OpPhi``, ``OpCopyObject``), which a GPU's register
allocation mostly removes. A count is static: a loop's body counts once whatever its trip
count, and a vector instruction counts once whatever its width.

The weighted figure (:data:`WEIGHTS`) is in FP32 fused multiply-add equivalents: after the
arithmetic-instruction throughput table of NVIDIA's CUDA C++ Programming Guide (section
"Arithmetic Instructions"), 64-128 32-bit floating-point add, multiply or multiply-add results
per clock per multiprocessor against 16 for 32-bit reciprocal, reciprocal square root,
base-2 logarithm and exponential, sine and cosine (compute capabilities 5.x-9.0): a
transcendental instruction is weighted 4. That table has no texture row: a texture read is
weighted 4 too (a filtered fetch at a quarter of the FMA rate, ignoring memory latency), a
branch 1.

Counts are cached by a hash of the source (in memory and under
:func:`vislight.files.cache_dir` ``("ops")``). Where a tool is missing, :func:`count_ops`
returns None and :func:`missing_tools_message` is the one line saying so.
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any

from vislight.files import atomic_write, cache_dir

__all__ = [
    "CLASSES",
    "TOOLS",
    "WEIGHTS",
    "OpsError",
    "classify",
    "count_ops",
    "missing_tools",
    "missing_tools_message",
    "weighted",
]

#: The instruction classes, in the order of every report.
CLASSES = ("arithmetic", "transcendental", "texture", "control")
#: FP32 FMA equivalents of one instruction of each class (see the module docstring).
WEIGHTS = {"arithmetic": 1.0, "transcendental": 4.0, "texture": 4.0, "control": 1.0}
#: The programs counting needs.
TOOLS = ("glslangValidator", "spirv-opt", "spirv-dis")
#: Raised into the version glslang accepts for OpenGL SPIR-V.
COUNT_VERSION = 330
_CACHE_TAG = "vislight-ops-1"

_TRANSCENDENTAL = {
    "Exp", "Exp2", "Log", "Log2", "Pow", "Sqrt", "InverseSqrt", "Sin", "Cos", "Tan", "Asin",
    "Acos", "Atan", "Atan2", "Sinh", "Cosh", "Tanh", "Asinh", "Acosh", "Atanh", "Normalize",
    "Length", "Distance", "Refract",
}  # fmt: skip
_CONTROL = {
    "OpBranch", "OpBranchConditional", "OpSwitch", "OpKill", "OpTerminateInvocation",
    "OpDemoteToHelperInvocation", "OpReturn", "OpReturnValue", "OpFunctionCall", "OpUnreachable",
}  # fmt: skip
_NOT_WORK_PREFIXES = ("OpType", "OpConstant", "OpSpecConstant", "OpDecorate", "OpMemberDecorate")
_NOT_WORK = {
    "OpCapability", "OpExtension", "OpExtInstImport", "OpMemoryModel", "OpEntryPoint",
    "OpExecutionMode", "OpSource", "OpSourceExtension", "OpName", "OpMemberName", "OpString",
    "OpLine", "OpNoLine", "OpModuleProcessed", "OpVariable", "OpFunction", "OpFunctionParameter",
    "OpFunctionEnd", "OpLabel", "OpSelectionMerge", "OpLoopMerge", "OpUndef",
    # data movement
    "OpLoad", "OpStore", "OpAccessChain", "OpInBoundsAccessChain", "OpCompositeConstruct",
    "OpCompositeExtract", "OpCompositeInsert", "OpVectorShuffle", "OpVectorExtractDynamic",
    "OpVectorInsertDynamic", "OpPhi", "OpCopyObject", "OpCopyMemory", "OpSampledImage",
    "OpImage", "OpBitcast",
}  # fmt: skip
_INSTRUCTION = re.compile(r"^\s*(?:%\S+\s*=\s*)?(Op\w+)(.*)$")
_MEMO: dict[str, dict[str, float] | None] = {}


class OpsError(RuntimeError):
    """A tool failed on a source (the message names the tool and its first error line)."""


def missing_tools() -> list[str]:
    """The programs of :data:`TOOLS` that are not on ``PATH``."""
    return [t for t in TOOLS if shutil.which(t) is None]


def missing_tools_message() -> str | None:
    """One line saying which tools are missing and how to install them; None when all are here."""
    missing = missing_tools()
    if not missing:
        return None
    return (
        f"instruction counts need {', '.join(missing)} (Debian: apt-get install glslang-tools "
        "spirv-tools, or make sysdeps): counts are left out (null)"
    )


def _opcode_class(opcode: str, rest: str) -> str | None:
    """The class of one instruction (None: not counted)."""
    if opcode in _NOT_WORK or opcode.startswith(_NOT_WORK_PREFIXES):
        return None
    if opcode in _CONTROL:
        return "control"
    if opcode.startswith("OpImage"):
        return "texture"
    if opcode == "OpExtInst":
        words = rest.split()
        name = words[2] if len(words) > 2 else ""  # %type %set Name operands...
        return "transcendental" if name in _TRANSCENDENTAL else "arithmetic"
    return "arithmetic"


def classify(disassembly: str) -> dict[str, int]:
    """The instructions of a ``spirv-dis`` listing counted by class (:data:`CLASSES`).

    Parameters
    ----------
    disassembly : str
        ``spirv-dis`` output (one instruction a line).

    Returns
    -------
    dict
        ``{"arithmetic": n, "transcendental": n, "texture": n, "control": n}``.

    Examples
    --------
    >>> classify('''
    ... %1 = OpFMul %float %a %b
    ... %2 = OpExtInst %float %glsl InverseSqrt %1
    ... %3 = OpImageSampleImplicitLod %v4float %s %uv
    ... OpBranch %4
    ... %5 = OpLoad %float %x
    ... ''')
    {'arithmetic': 1, 'transcendental': 1, 'texture': 1, 'control': 1}
    """
    counts = dict.fromkeys(CLASSES, 0)
    for line in disassembly.splitlines():
        m = _INSTRUCTION.match(line)
        if m is None:
            continue
        cls = _opcode_class(m.group(1), m.group(2))
        if cls is not None:
            counts[cls] += 1
    return counts


def weighted(counts: dict[str, Any]) -> float:
    """The counts' weighted sum in FMA equivalents (:data:`WEIGHTS`)."""
    return float(sum(WEIGHTS[c] * counts[c] for c in CLASSES))


_BOOL_UNIFORM = re.compile(r"uniform\s+bool\s+(\w+)\s*;")


def _countable(source: str) -> str:
    """``source`` with its ``#version`` line raised to :data:`COUNT_VERSION` (or one added) and
    each ``uniform bool X;`` (VTK's ``showTexturesOnBackface``; SPIR-V has no boolean in a
    uniform block) read from an ``int`` (``#define X (vl_ops_X != 0)``)."""
    source = _BOOL_UNIFORM.sub(
        lambda m: f"uniform int vl_ops_{m[1]};\n#define {m[1]} (vl_ops_{m[1]} != 0)\n", source
    )
    lines = source.splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"\s*#version\s+(\d+)(.*)$", line)
        if m:
            if int(m.group(1)) < COUNT_VERSION:
                lines[i] = f"#version {COUNT_VERSION}{m.group(2)}"
            return "\n".join(lines) + "\n"
    return f"#version {COUNT_VERSION}\n" + source


def _run(cmd: list[str], tool: str) -> None:
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        text = (r.stdout + r.stderr).strip().splitlines()
        first = next((t for t in text if "ERROR" in t or "error" in t), text[0] if text else "")
        raise OpsError(f"{tool} failed: {first.strip()}")


def _compile_and_count(source: str) -> dict[str, float]:
    with tempfile.TemporaryDirectory(prefix="vislight-ops-") as td:
        d = Path(td)
        (d / "f.frag").write_text(_countable(source))
        _run(["glslangValidator", "-G", "--aml", "--amb", "-o", str(d / "f.spv"),
              str(d / "f.frag")], "glslangValidator")  # fmt: skip
        _run(["spirv-opt", "-O", str(d / "f.spv"), "-o", str(d / "o.spv")], "spirv-opt")
        r = subprocess.run(
            ["spirv-dis", "--raw-id", str(d / "o.spv")], capture_output=True, text=True, timeout=60
        )
        if r.returncode != 0:
            raise OpsError(f"spirv-dis failed: {r.stderr.strip()}")
    counts: dict[str, float] = dict(classify(r.stdout))
    counts["weighted"] = weighted(counts)
    return counts


def count_ops(source: str, use_cache: bool = True) -> dict[str, float] | None:
    """The instruction counts of the fragment shader ``source`` (the full source VTK compiles).

    Parameters
    ----------
    source : str
    use_cache : bool
        Read and write the counts cached by the source's hash.

    Returns
    -------
    dict or None
        ``{"arithmetic": n, "transcendental": n, "texture": n, "control": n, "weighted": x}``;
        None where a tool is missing (:func:`missing_tools_message`).

    Raises
    ------
    OpsError
        A tool failed on this source.
    """
    if missing_tools():
        return None
    key = hashlib.sha256(f"{_CACHE_TAG}\n{source}".encode()).hexdigest()
    if use_cache and key in _MEMO:
        return dict(_MEMO[key])
    path = cache_dir("ops") / f"{key}.json"
    counts = None
    if use_cache and path.is_file():
        try:
            counts = {c: json.loads(path.read_text())[c] for c in (*CLASSES, "weighted")}
        except (OSError, ValueError, KeyError, TypeError):
            counts = None
    if counts is None:
        counts = _compile_and_count(source)
        if use_cache:
            try:
                atomic_write(path, json.dumps(counts))
            except OSError:
                pass
    _MEMO[key] = dict(counts)
    return counts
