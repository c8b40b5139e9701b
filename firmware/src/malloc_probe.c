/* Link probe (tests/firmware, firmware.no_heap_link): references malloc, so linking it with the
   firmware's options must fail with "undefined reference to `__wrap_malloc'". */
#include <stdlib.h>

int main(void) {
  void* volatile p = malloc(16);
  return p != 0;
}
