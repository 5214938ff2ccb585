"""Instruction counts of a fragment shader (vislight.shaders.spirv): the classes, the weights,
the version and boolean-uniform rewrites, the cache by the source's hash, the missing tools."""

from __future__ import annotations

import json

import pytest

from vislight.shaders import spirv

LISTING = """
; SPIR-V
               OpCapability Shader
          %1 = OpExtInstImport "GLSL.std.450"
               OpDecorate %color Location 0
      %float = OpTypeFloat 32
         %c1 = OpConstant %float 1
          %x = OpVariable %_ptr_Input_float Input
          %2 = OpLoad %float %x
          %3 = OpFMul %float %2 %2
          %4 = OpDot %float %v %v
          %5 = OpExtInst %float %1 InverseSqrt %4
          %6 = OpExtInst %float %1 FMax %5 %c1
          %7 = OpExtInst %float %1 Pow %6 %2
          %8 = OpImageSampleImplicitLod %v4float %s %uv
          %9 = OpFOrdGreaterThan %bool %3 %c1
               OpSelectionMerge %10 None
               OpBranchConditional %9 %11 %10
         %11 = OpLabel
               OpKill
         %10 = OpLabel
         %12 = OpCompositeConstruct %v4float %7 %7 %7 %c1
               OpStore %color %12
               OpReturn
               OpFunctionEnd
"""


def test_instructions_are_counted_by_class_and_declarations_left_out():
    counts = spirv.classify(LISTING)
    assert counts == {"arithmetic": 4, "transcendental": 2, "texture": 1, "control": 3}
    # FMA equivalents: a transcendental instruction and a texture read are 4 each
    assert spirv.weighted(counts) == 4 + 2 * 4 + 4 + 3
    assert spirv.WEIGHTS["transcendental"] == 4 * spirv.WEIGHTS["arithmetic"]


def test_vtks_version_and_boolean_uniforms_are_rewritten_for_counting():
    src = "#version 150\nuniform bool showTexturesOnBackface;\nvoid main() {}\n"
    out = spirv._countable(src)
    assert out.startswith("#version 330\n")
    assert "uniform bool" not in out and "uniform int vl_ops_showTexturesOnBackface;" in out
    assert "#define showTexturesOnBackface (vl_ops_showTexturesOnBackface != 0)" in out
    assert spirv._countable("#version 450\nvoid main() {}\n").startswith("#version 450\n")


SHADER = """#version 150
uniform float k;
uniform sampler2D tex;
in vec2 uv;
out vec4 fragOutput0;
void main() {
  vec3 c = texture(tex, uv).rgb;
  float p = pow(max(c.r, 0.0), k) + inversesqrt(k + 1.0);
  if (p < 0.0) discard;
  fragOutput0 = vec4(c * p, 1.0);
}
"""


@pytest.mark.skipif(bool(spirv.missing_tools()), reason="glslang-tools / spirv-tools missing")
def test_a_shader_compiles_to_counts_cached_by_its_hash(tmp_path, monkeypatch):
    monkeypatch.setenv("VISLIGHT_CACHE", str(tmp_path))
    monkeypatch.setattr(spirv, "_MEMO", {})
    counts = spirv.count_ops(SHADER)
    assert list(counts) == [*spirv.CLASSES, "weighted"]
    assert counts["texture"] == 1 and counts["transcendental"] == 2 and counts["control"] >= 1
    assert counts["weighted"] == spirv.weighted(counts)
    (entry,) = (tmp_path / "ops").glob("*.json")
    assert json.loads(entry.read_text()) == counts

    def fail(source):
        raise AssertionError("compiled again")

    monkeypatch.setattr(spirv, "_compile_and_count", fail)
    monkeypatch.setattr(spirv, "_MEMO", {})
    assert spirv.count_ops(SHADER) == counts  # from the disk cache
    assert spirv.count_ops(SHADER) == counts  # from memory
    with pytest.raises(AssertionError, match="compiled again"):
        spirv.count_ops(SHADER.replace("1.0);", "2.0);"))  # another source, another hash


@pytest.mark.skipif(bool(spirv.missing_tools()), reason="glslang-tools / spirv-tools missing")
def test_a_tool_failing_names_itself(monkeypatch):
    monkeypatch.setattr(spirv, "_MEMO", {})
    with pytest.raises(spirv.OpsError, match="glslangValidator failed"):
        spirv.count_ops("void main() { undeclared = 1.0; }\n", use_cache=False)


def test_missing_tools_give_one_line_and_no_counts(monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))  # none of the tools there
    assert spirv.missing_tools() == list(spirv.TOOLS)
    message = spirv.missing_tools_message()
    assert "\n" not in message and "glslangValidator" in message and "spirv-tools" in message
    assert spirv.count_ops(SHADER) is None
