/* The part of ODE's public API that ode-sys binds. ode.h pulls in every
 * public header; bindgen's allowlist keeps only the names beginning with `d`. */
#include <ode/ode.h>
