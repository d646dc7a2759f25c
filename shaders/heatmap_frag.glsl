#version 330 core
// Colour pass of the FSR heat map, at the on-screen resolution: the pressure field of
// heatmap_field_frag.glsl (a coarse grid covering the same rectangle; the field is smooth, so
// bilinear filtering reproduces it) through the colour map, masked by the body outline computed
// here per pixel so the edge stays crisp. Outside the body mask it is transparent.
in vec2 uv;
out vec4 colour;

uniform sampler2D field;    // R: the interpolated reading 0..1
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
  float v = pow(clamp(texture(field, uv).r, 0.0, 1.0), gamma);
  colour = vec4(heat(v), inside);
}
