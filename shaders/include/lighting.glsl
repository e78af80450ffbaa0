// The crystal's lighting: Lambert + ambient sky, Phong specular with a Fresnel weight,
// and Henyey-Greenstein scattering in Schlick's form.
#ifndef LIGHTING_GLSL
#define LIGHTING_GLSL

#define PI 3.14159265358979

struct Material {
    vec3 albedo;
    vec3 specular_color;
    float specular_power;
    float translucency; // the phase function's g
    float edge;         // Voronoi edge distance, cell units
};

struct Light {
    vec3 dir;     // unit vector towards the light
    vec3 color;
    vec3 ambient;
};

// Schlick's approximation of the Henyey-Greenstein phase function. g is clamped so k <= 1.
float schlick_phase(float g, float cos_theta) {
    float gc = min(g, 0.9381);
    float k = 1.55 * gc - 0.55 * gc * gc * gc;
    float denom = 1.0 - k * cos_theta;
    return (1.0 - k * k) / (4.0 * PI * denom * denom);
}

// N: unit normal out of the surface; V: unit vector towards the viewer.
vec3 shade_crystal(Material m, Light l, vec3 N, vec3 V) {
    float n_dot_l = max(dot(N, l.dir), 0.0);
    vec3 diffuse = m.albedo * (n_dot_l * l.color + l.ambient);

    vec3 H = normalize(l.dir + V);
    float f = 1.0 - max(dot(H, V), 0.0);
    float f2 = f * f;
    float fresnel = f2 * f2 * f; // (1 - H.V)^5
    vec3 R = reflect(-l.dir, N);
    float r_dot_v = max(dot(R, V), 0.0);
    vec3 specular = l.color * mix(m.specular_color, vec3(1.0), fresnel) * pow(r_dot_v, m.specular_power);

    float cos_theta = dot(-V, l.dir);
    vec3 scatter = schlick_phase(m.translucency, cos_theta) * m.edge * m.albedo * l.color;

    return diffuse + specular + scatter;
}

#endif
