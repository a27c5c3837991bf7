#version 450 core
// One colour per draw (sRGB-encoded, as the resolved image it is drawn over), blended by its alpha.
uniform vec4 color;
layout(location = 0) out vec4 out_color;

void main() { out_color = color; }
