/* What the native client's other files call back in client.c. */
#ifndef FXC_NATIVE_CLIENT_H
#define FXC_NATIVE_CLIENT_H

/* Exec the Python console script with this process's command line (client.c's header says
   what it keeps); `why` is what --native-client-key prints instead. Never returns. */
_Noreturn void fallback(const char *why);

#endif
