#version 330 core
// Field pass of the FSR heat map: the pressure field on a coarse grid (a texel every ~sigma/6;
// the colour pass, heatmap_frag.glsl, magnifies it with bilinear filtering). Each sensor is one
// texel of `sensors` (x, y in metres on the top view, normalised reading 0..1, unused). The
// field between sensors is a Gaussian-weighted average:
//   v(p) = sum w_i v_i / max(sum w_i, 1),  w_i = exp(-d_i^2 / 2s^2).
// Dividing by at least 1 makes the field fade to zero away from every sensor instead of
// extrapolating a lone reading over the whole body.
in vec2 uv;
out vec4 value;

uniform sampler2D sensors;
uniform int sensorCount;
uniform float sigma;  // metres
uniform vec4 bounds;  // world xmin, ymin, xmax, ymax of the texture

void main() {
  vec2 p = mix(bounds.xy, bounds.zw, uv);
  float wsum = 0.0;
  float vsum = 0.0;
  float inv = 1.0 / (2.0 * sigma * sigma);
  for (int i = 0; i < sensorCount; ++i) {
    vec4 s = texelFetch(sensors, ivec2(i, 0), 0);
    vec2 d = p - s.xy;
    float w = exp(-dot(d, d) * inv);
    wsum += w;
    vsum += w * s.z;
  }
  value = vec4(vsum / max(wsum, 1.0), 0.0, 0.0, 1.0);
}
