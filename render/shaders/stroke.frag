#version 330
// Shading of a style: 0 solid ink, 1 pencil (graphite caught by paper grain, lighter at the
// stroke's edges), 2 brush (a bristle picture mapped along the stroke: skeletal strokes).
uniform int shading;
uniform float unit;          // canvas units per reference face size, so grain scales with it
uniform sampler2D brush;

in vec2 v_pos;
in vec2 v_uv;
flat in float v_kind;
in vec4 v_color;
out vec4 frag;

float hash(vec2 p) {
    p = fract(p * vec2(443.897, 441.423));
    p += dot(p, p.yx + 19.19);
    return fract((p.x + p.y) * p.x);
}

float noise(vec2 p) {
    vec2 i = floor(p), f = fract(p);
    vec2 w = f * f * (3.0 - 2.0 * f);
    return mix(mix(hash(i), hash(i + vec2(1, 0)), w.x),
               mix(hash(i + vec2(0, 1)), hash(i + vec2(1, 1)), w.x), w.y);
}

void main() {
    float a = v_color.a;
    if (shading == 1) {
        vec2 q = v_pos / unit;
        float tooth = 0.55 * noise(q * 1.7) + 0.3 * noise(q * 4.1 + 7.0) + 0.15 * noise(q * 0.35);
        if (v_kind > 0.5) {
            float pressure = 1.0 - 0.45 * v_uv.y * v_uv.y;
            a *= pressure * (0.3 + 0.62 * smoothstep(0.2, 0.72, tooth));
        } else {
            frag = vec4(v_color.rgb * (0.93 + 0.07 * tooth), 1.0);  // fills show the paper's tooth
            return;
        }
    } else if (shading == 2 && v_kind > 0.5) {
        a *= texture(brush, vec2(v_uv.x, 0.5 + 0.5 * v_uv.y)).r;
    }
    frag = vec4(v_color.rgb * a, a);  // premultiplied
}
