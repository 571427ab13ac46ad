/* Test plugin built "for" a future ABI major: the host must refuse it. */
#include <fountain/plugin.h>

FTN_EXPORT const ftn_plugin_entry fountain_plugin_entry = {
    sizeof(ftn_plugin_entry), {FTN_ABI_MAJOR + 1, 0, 0}, "fountain-test-bad-abi", {1, 0, 0}, 0, 0};
