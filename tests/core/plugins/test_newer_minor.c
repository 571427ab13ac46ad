/* Test plugin that needs a newer minor ABI than the host has. */
#include <fountain/plugin.h>

FTN_EXPORT const ftn_plugin_entry fountain_plugin_entry = {
    sizeof(ftn_plugin_entry), {FTN_ABI_MAJOR, FTN_ABI_MINOR + 1, 0}, "fountain-test-newer-minor", {1, 0, 0}, 0, 0};
