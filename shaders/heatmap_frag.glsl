#version 330 core
// Pressure heat map of the FSR map view. Each sensor is one texel of `sensors`
// (x, y in metres on the top view, normalised reading 0..1, unused). The field between sensors
// is a Gaussian-weighted average: v(p) = sum w_i v_i / max(sum w_i, 1), w_i = exp(-d_i^2 / 2s^2).
// Dividing by at least 1 makes the field fade to zero away from every sensor instead of
// extrapolating a lone reading over the whole body. Outside the body mask it is transparent.
in vec2 uv;
out vec4 colour;

uniform sampler2D sensors;
uniform int sensorCount;
uniform float sigma;        // metres
uniform vec4 bounds;        // world xmin, ymin, xmax, ymax of the texture
uniform vec2 bodyCentre;    // world
uniform vec2 bodyHalfSize;  // world
uniform float bodyExponent; // superellipse exponent: 2 = ellipse, large = rectangle
uniform float gamma;        // display gamma on the value (1 = linear)

vec3 heat(float t) {
  // Yellow-orange-red (ColorBrewer YlOrRd), light at zero so an untouched body reads as calm.
  const vec3 c0 = vec3(1.000, 0.992, 0.902);
  const vec3 c1 = vec3(0.996, 0.851, 0.463);
  const vec3 c2 = vec3(0.992, 0.553, 0.235);
  const vec3 c3 = vec3(0.890, 0.102, 0.110);
  const vec3 c4 = vec3(0.502, 0.000, 0.149);
  t = clamp(t, 0.0, 1.0) * 4.0;
  if (t < 1.0) return mix(c0, c1, t);
  if (t < 2.0) return mix(c1, c2, t - 1.0);
  if (t < 3.0) return mix(c2, c3, t - 2.0);
  return mix(c3, c4, t - 3.0);
}

void main() {
  vec2 p = mix(bounds.xy, bounds.zw, uv);
  vec2 q = abs((p - bodyCentre) / bodyHalfSize);
  float m = pow(q.x, bodyExponent) + pow(q.y, bodyExponent);
  float edge = max(fwidth(m), 1e-4);
  float inside = 1.0 - smoothstep(1.0 - edge, 1.0 + edge, m);
  if (inside <= 0.0) {
    colour = vec4(0.0);
    return;
  }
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
  float v = pow(clamp(vsum / max(wsum, 1.0), 0.0, 1.0), gamma);
  colour = vec4(heat(v), inside);
}
