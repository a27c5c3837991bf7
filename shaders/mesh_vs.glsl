#version 450 core
// Ground-truth mesh renderer, vertex stage: triangles with interpolated (crease-aware) vertex normals.
#include "frame.glsl"

layout(location = PS_ATTR_MESH_POSITION) in vec3 a_position;
layout(location = PS_ATTR_MESH_NORMAL) in vec3 a_normal;
layout(location = PS_ATTR_MESH_COLOR) in vec4 a_color;

uniform vec3 origin_eye;

out vec3 v_eye;
out vec3 v_normal;
out vec4 v_color;

void main() {
  mat3 r = mat3(frame.view_rot);
  v_eye = frame.scale.x * (r * a_position + origin_eye);
  v_normal = r * a_normal;
  v_color = a_color;
  gl_Position = frame.proj * vec4(v_eye, 1.0);
}
