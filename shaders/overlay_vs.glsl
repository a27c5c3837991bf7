#version 450 core
// Text and panels of the viewer's heads-up display: 2-d positions in framebuffer pixels (y down).
layout(location = 0) in vec2 a_pixel;
uniform vec2 viewport;

void main() { gl_Position = vec4(2.0 * a_pixel.x / viewport.x - 1.0, 1.0 - 2.0 * a_pixel.y / viewport.y, 0.0, 1.0); }
