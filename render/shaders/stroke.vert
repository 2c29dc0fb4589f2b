#version 330
// Canvas units in, clip space out; every primitive of one line shares one depth, so that with
// depth test LESS each sample is painted once per line (no double-dark overlaps) and later
// lines paint over earlier ones.
uniform vec4 view;  // ndc = pos * view.xy + view.zw

in vec2 in_pos;
in float in_depth;
in vec2 in_uv;      // u: 0..1 along the stroke, v: -1..1 across it
in float in_kind;   // 0 fill, 1 stroke
in vec4 in_color;

out vec2 v_pos;
out vec2 v_uv;
flat out float v_kind;
out vec4 v_color;

void main() {
    v_pos = in_pos;
    v_uv = in_uv;
    v_kind = in_kind;
    v_color = in_color;
    gl_Position = vec4(in_pos * view.xy + view.zw, in_depth, 1.0);
}
