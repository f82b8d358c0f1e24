// Each line is one construct the device-code check must reject.
#include <vector>
int* make() { return new int(1); }
void raise() { throw 1; }
void release(void* p) { free(p); }
void drop(int* p) { delete p; }
