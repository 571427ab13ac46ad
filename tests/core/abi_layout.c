/* Compiled as C99: the ABI header must be valid C, and its layout must be
 * what C++ sees (test_abi.cpp compares). */
#include <fountain/plugin.h>
#include <fountain/random.h>
#include <fountain/wind.h>

#include <stddef.h>

#define FTN_C_ASSERT(name, cond) typedef char name[(cond) ? 1 : -1]
FTN_C_ASSERT(struct_size_first_particles, offsetof(ftn_particles, struct_size) == 0);
FTN_C_ASSERT(struct_size_first_module, offsetof(ftn_module_desc, struct_size) == 0);
FTN_C_ASSERT(struct_size_first_entry, offsetof(ftn_plugin_entry, struct_size) == 0);
FTN_C_ASSERT(abi_after_size, offsetof(ftn_plugin_entry, abi) == 4);

size_t ftn_c_layout(int which) {
    switch (which) {
        case 0: return sizeof(ftn_plugin_entry);
        case 1: return sizeof(ftn_module_desc);
        case 2: return sizeof(ftn_particles);
        case 3: return sizeof(ftn_host);
        case 4: return sizeof(ftn_mesh);
        case 5: return sizeof(ftn_param_desc);
        case 6: return offsetof(ftn_module_desc, create);
        case 7: return offsetof(ftn_particles, channels);
        case 8: return sizeof(ftn_heightfield);
        case 9: return sizeof(ftn_wetmap);
        default: return 0;
    }
}

/* The scalar sizes as C sees them: one per ftn_scalar, then an unknown type. */
uint32_t ftn_c_scalar_size(uint32_t scalar) { return ftn_scalar_size(scalar); }

double ftn_c_random(void) { return ftn_random_uniform(1, 2, 3, 4, 5); }

/* wind.h is C99 too: the gust field of a fixed wind at one point. */
double ftn_c_wind(void) {
    ftn_wind w = {{1.0, 0.0, 0.0}, 0.5, 3.0, 2.0};
    ftn_wind_field f;
    double x[3] = {0.5, 0.25, 1.0}, out[3];
    ftn_wind_prepare(&w, 7, &f);
    ftn_wind_at(&f, x, 1.5, out);
    return out[0] + out[1] + out[2];
}
