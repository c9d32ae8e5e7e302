/* ODE reports errors through printf-style callbacks taking a va_list, which
 * Rust cannot format portably. These C trampolines format the message and
 * pass the finished string to Rust (reach_ode_log in src/init.rs). */
#include <stdarg.h>
#include <stdio.h>
#include <ode/ode.h>

/* kind: 0 error, 1 debug (internal error), 2 message. */
extern void reach_ode_log(int kind, int errnum, const char *text);

static void forward(int kind, int errnum, const char *fmt, va_list ap)
{
    char buf[1024];
    vsnprintf(buf, sizeof buf, fmt ? fmt : "(no message)", ap);
    reach_ode_log(kind, errnum, buf);
}

static void on_error(int errnum, const char *msg, va_list ap) { forward(0, errnum, msg, ap); }
static void on_debug(int errnum, const char *msg, va_list ap) { forward(1, errnum, msg, ap); }
static void on_message(int errnum, const char *msg, va_list ap) { forward(2, errnum, msg, ap); }

void reach_install_ode_handlers(void)
{
    dSetErrorHandler(on_error);
    dSetDebugHandler(on_debug);
    dSetMessageHandler(on_message);
}
