/* The static libstdc++ of Debian 12 (GCC 12) references arc4random, new in glibc 2.36, from
 * std::random_device, which this program never uses. Defining it here keeps the bundle's newest
 * glibc symbol at 2.34 (Ubuntu 22.04, RHEL 9), the systems a GPU machine is likely to run.
 * Same contract: cryptographically random bits, from the kernel (getrandom, glibc 2.25). */
#include <stdint.h>
#include <sys/random.h>

uint32_t arc4random(void) {
    uint32_t v = 0;
    while (getrandom(&v, sizeof v, 0) != (ssize_t)sizeof v) {
    }
    return v;
}
