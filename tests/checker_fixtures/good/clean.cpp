// Constructs that look close but are allowed.
#include <array>
struct NoCopy { NoCopy(const NoCopy&) = delete; };
const char* text = "new delete throw";
int renewal(int newest) { return newest; }
