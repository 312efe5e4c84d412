/* The native front door of `fxc server`: what .venv/bin/fxc is after `make setup`.

Input:  its own command line, environment, current folder, umask and standard descriptors,
        and what fxc/cli/native.py computed once at build time with the venv's python
        (fxc_native.h, on the include path: the interpreter, its stat line, version, flags,
        import-path folders, the package's folder, the protocol number).
Output: for a compile line that fxc/cli/handover.py would hand over, the server's child's
        exit status (or death by its signal), exactly as handover._request/_wait give it;
        in every other case an exec of the Python console script (pip's, moved to
        FXC_SCRIPT by native.py), so that the behaviour is the Python client's, byte for byte.

The files: client.c (this one: which lines, the key, the request), marshal.c (the messages'
encoding), sha256.c (the key's digest), buf.c (the byte buffer they write into); native.py
compiles every .c file of this folder.

Why: a Python client costs 19-25 ms CPU (a bare interpreter's start) for a compile whose
served child costs 30-50; this one costs well under a millisecond.

Invariants:
- The socket name is handover.digest(handover.key_parts()) of this environment, computed
  here: the "python" part from the build-time facts and a stat of the interpreter now (a
  different stat line than at build time: exec Python), the import-path folders stat-ed
  now (but the checkout that holds the package), the glslang library (FXC_GLSLANG_LIB's rule),
  the environment part (FXC_* but the server's own, the locale's), the protocol, sha256
  (sha256.c). tests/cli/test_native_client.py checks it equals Python's.
- What only Python can tell is never guessed: any PYTHON* variable, a C/POSIX or non-UTF-8
  LC_CTYPE locale (Python's locale coercion and UTF-8 mode change its environment and flags),
  an argument or environment entry that is not UTF-8, HOME unset where the folder needs it:
  exec Python. So is anything unexpected before the go byte (no folder, no socket of this
  name, a failed connect or send, a refusal, a malformed or late acknowledgement).
- After the go byte the request is the server's, as in handover._wait: SIGINT, SIGTERM and
  SIGHUP (but those this process ignores) are forwarded as one byte each; {"signal": s} makes
  this process die of s; {"exit": n} is the exit status. A server that went away, or a child
  that ended, before the child's {FXC_BEGAN: true} (its message before it runs anything)
  ran nothing of the request:
  Python compiles it (the fallback), or a signal forwarded meanwhile acts here. Anything
  else (the server gone after the child began, a malformed message) is the internal error,
  exit 3. Nothing is ever compiled twice: once the child began there is no fallback.
- The exec of Python changes nothing of the process: environment, signal dispositions and
  mask, descriptors (every descriptor opened here is close-on-exec). One exception: once a
  request was sent to this build's server and it did not take it (no acknowledgement within
  FXC_ACK_TIMEOUT_S, a refusal), Python runs with FXC_NO_SERVER=1, so the same server is not
  asked and waited for a second time; the compile runs in process at once. Its argv is
  [python, FXC_SCRIPT, the path this program was run as (AT_EXECFN, the one the kernel gives a
  script), args...]; the script drops the first, so sys.argv is what the console script had.
- `fxc --native-client-key` (debugging and the suite): prints the socket name, the server
  folder (a line each) and then the key parts (marshal), or "fallback: WHY" and exit 1;
  nothing else is looked at. The suite compares the name, the folder and the parts with
  handover's. (A Python client takes the flag for a usage error.)
*/
#define _GNU_SOURCE
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <langinfo.h>
#include <locale.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/auxv.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/un.h>
#include <unistd.h>

#include "buf.h"
#include "client.h"
#include "fxc_native.h"      /* the build-time facts: fxc/cli/native.py writes it */
#include "marshal.h"
#include "sha256.h"

extern char **environ;

/* ---- the key (handover.key_parts / digest) --------------------------------------------- */

static int g_debug;                 /* --native-client-key */
static int g_tried;                 /* a request was sent to this build's server */
static int g_argc;
static char **g_argv;

/* Exec the Python console script (see the header); never returns. */
void fallback(const char *why) {
    if (g_debug) {
        printf("fallback: %s\n", why);
        exit(1);
    }
    /* the server this build's key names was asked and did not take the request (no ack in
       time, a refusal): Python's client would ask it again and wait as long once more, so
       the Python run is told to compile in process (FXC_NO_SERVER is the server's own
       variable, in no key) */
    if (g_tried && setenv(FXC_NO_SERVER_ENV, "1", 1) != 0) {
        fprintf(stderr, "fxc: cannot set %s: %s\n", FXC_NO_SERVER_ENV, strerror(errno));
        _exit(127);
    }
    char **args = calloc((size_t)g_argc + 3, sizeof *args);
    if (args) {
        const char *self = (const char *)getauxval(AT_EXECFN);
        args[0] = (char *)FXC_PYTHON;
        args[1] = (char *)FXC_SCRIPT;
        args[2] = (char *)(self ? self : g_argv[0]);
        for (int i = 1; i < g_argc; i++) args[i + 2] = g_argv[i];
        execv(FXC_PYTHON, args);
    }
    fprintf(stderr, "fxc: cannot run %s: %s\n", FXC_PYTHON, strerror(errno));
    _exit(127);
}

/* handover._stat_line */
static void stat_line(buf *b, const char *path) {
    struct stat st;
    puts_(b, path);
    if (stat(path, &st) != 0) {
        puts_(b, "=none");
        return;
    }
    puts_(b, "=");
    putll(b, (long long)st.st_size);
    puts_(b, ":");
    putll(b, (long long)st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec);
    puts_(b, ":");
    putull(b, (unsigned long long)st.st_ino);
}

/* Python's strict UTF-8 (no surrogates, no overlong forms, at most U+10FFFF). */
static int utf8_ok(const unsigned char *s) {
    while (*s) {
        unsigned c = *s;
        int more;
        unsigned min, cp;
        if (c < 0x80) { s++; continue; }
        if (c >= 0xc2 && c <= 0xdf) { more = 1; min = 0x80; cp = c & 0x1f; }
        else if (c >= 0xe0 && c <= 0xef) { more = 2; min = 0x800; cp = c & 0x0f; }
        else if (c >= 0xf0 && c <= 0xf4) { more = 3; min = 0x10000; cp = c & 0x07; }
        else return 0;
        for (int k = 1; k <= more; k++) {
            if ((s[k] & 0xc0) != 0x80) return 0;
            cp = cp << 6 | (s[k] & 0x3f);
        }
        if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
        s += more + 1;
    }
    return 1;
}

/* os.environ as Python builds it: the first '=' splits, the first of equal names wins. */
typedef struct { const char *entry; size_t klen; } envvar;
static envvar *g_env;
static size_t g_nenv;

static void read_env(void) {
    size_t n = 0;
    for (char **e = environ; *e; e++) n++;
    g_env = calloc(n + 1, sizeof *g_env);
    if (!g_env) fallback("out of memory");
    for (char **e = environ; *e; e++) {
        const char *eq = strchr(*e, '=');
        if (!eq) continue;
        size_t klen = (size_t)(eq - *e);
        int seen = 0;
        for (size_t k = 0; k < g_nenv && !seen; k++)
            seen = g_env[k].klen == klen && !memcmp(g_env[k].entry, *e, klen);
        if (!seen) g_env[g_nenv++] = (envvar){*e, klen};
    }
}

static int env_named(const envvar *v, const char *name) {
    return v->klen == strlen(name) && !memcmp(v->entry, name, v->klen);
}

/* os.environ.get(name): NULL when unset. */
static const char *env_get(const char *name) {
    for (size_t k = 0; k < g_nenv; k++)
        if (env_named(&g_env[k], name)) return g_env[k].entry + g_env[k].klen + 1;
    return NULL;
}

static int in_list(const envvar *v, const char *const *names) {
    for (; *names; names++)
        if (env_named(v, *names)) return 1;
    return 0;
}

static int env_order(const void *a, const void *b) {
    const envvar *x = a, *y = b;
    size_t n = x->klen < y->klen ? x->klen : y->klen;
    int c = memcmp(x->entry, y->entry, n);
    return c ? c : (x->klen > y->klen) - (x->klen < y->klen);
}

/* Where Python's start would differ from the build-time facts: exec it instead. */
static void check_python_env(void) {
    for (size_t k = 0; k < g_nenv; k++) {
        if (g_env[k].klen >= 6 && !memcmp(g_env[k].entry, "PYTHON", 6))
            fallback("a PYTHON* variable is set");
        if (!utf8_ok((const unsigned char *)g_env[k].entry))
            fallback("an environment entry is not UTF-8");
    }
    for (int i = 0; i < g_argc; i++)
        if (!utf8_ok((const unsigned char *)g_argv[i])) fallback("an argument is not UTF-8");
    /* Python's pre-initialisation: LC_CTYPE from the environment; the C or POSIX locale
       means locale coercion or UTF-8 mode (another environment, other flags) */
    const char *loc = setlocale(LC_CTYPE, "");
    if (!loc) loc = setlocale(LC_CTYPE, NULL);
    if (!loc || !strcmp(loc, "C") || !strcmp(loc, "POSIX"))
        fallback("the C locale (Python coerces it)");
    if (strcmp(nl_langinfo(CODESET), "UTF-8"))
        fallback("a locale whose encoding is not UTF-8");
}

typedef struct { const char *name; buf value; } part;
enum { P_ENV, P_PACKAGE, P_SOURCES, P_GLSLANG, P_IMPORT, P_PROTOCOL, P_PYTHON, NPARTS };

/* handover.key_parts() for a server that watches its sources; its parts in name order. */
static void key_parts(part parts[NPARTS]) {
    static const char *const names[NPARTS] = {"environment", "fxc package", "fxc sources",
                                              "glslang library", "import path", "protocol",
                                              "python"};
    for (int i = 0; i < NPARTS; i++) parts[i] = (part){names[i], {0}};

    buf exe = {0};
    stat_line(&exe, FXC_PYTHON);
    if (strcmp(exe.p, FXC_PYTHON_STAT)) fallback("the interpreter changed since the build");
    buf *py = &parts[P_PYTHON].value;
    puts_(py, FXC_PYTHON);
    puts_(py, " ");
    puts_(py, exe.p);
    put(py, FXC_PYTHON_REST, sizeof FXC_PYTHON_REST - 1);
    free(exe.p);

    buf *ip = &parts[P_IMPORT].value;
    for (size_t i = 0; FXC_IMPORT_PATH[i]; i++) {
        if (i) puts_(ip, "\n");
        if (FXC_IMPORT_HOLDS[i]) {
            puts_(ip, FXC_IMPORT_PATH[i]);
            puts_(ip, "=holds the package");
        } else {
            stat_line(ip, FXC_IMPORT_PATH[i]);
        }
    }

    const char *lib = env_get("FXC_GLSLANG_LIB");   /* set but empty: no library */
    stat_line(&parts[P_GLSLANG].value, lib ? lib : FXC_GLSLANG_DEFAULT);

    envvar *keyed = calloc(g_nenv + 1, sizeof *keyed);
    size_t n = 0;
    if (!keyed) fallback("out of memory");
    for (size_t k = 0; k < g_nenv; k++) {
        const envvar *v = &g_env[k];
        if ((v->klen >= 4 && !memcmp(v->entry, "FXC_", 4) && !in_list(v, FXC_OWN_ENV))
            || in_list(v, FXC_LOCALE_ENV))
            keyed[n++] = *v;
    }
    qsort(keyed, n, sizeof *keyed, env_order);
    for (size_t k = 0; k < n; k++) {
        if (k) puts_(&parts[P_ENV].value, "\n");
        puts_(&parts[P_ENV].value, keyed[k].entry);
    }
    free(keyed);

    puts_(&parts[P_PACKAGE].value, FXC_PACKAGE);
    puts_(&parts[P_SOURCES].value, FXC_WATCHED);
    puts_(&parts[P_PROTOCOL].value, FXC_PROTOCOL);
    for (int i = 0; i < NPARTS; i++) puts_(&parts[i].value, "");   /* "" is a value too */
}

/* handover.digest: sha256 of "k\0v\0k\0v..." in name order, its first 24 hex digits. */
static void digest(part parts[NPARTS], char name[25]) {
    buf all = {0};
    for (int i = 0; i < NPARTS; i++) {
        if (i) put(&all, "", 1);
        put(&all, parts[i].name, strlen(parts[i].name) + 1);
        put(&all, parts[i].value.p, parts[i].value.n);
    }
    char hex[65];
    sha256_hex(all.p, all.n, hex);
    free(all.p);
    memcpy(name, hex, 24);
    name[24] = 0;
}

static void m_parts(buf *b, part parts[NPARTS]) {
    put(b, "{", 1);
    for (int i = 0; i < NPARTS; i++) {
        m_cstr(b, parts[i].name);
        m_str(b, parts[i].value.p, parts[i].value.n);
    }
    put(b, "0", 1);
}

/* ---- which command lines (fxc.cli.is_compile, handover.wanted, handover.server_dir) ----- */

static int exists(const char *p) { struct stat st; return stat(p, &st) == 0; }

static int is_file(const char *p) { struct stat st; return stat(p, &st) == 0 && S_ISREG(st.st_mode); }

static int fxc_exe_first(const char *a) {
    if (!strcmp(a, "-h") || !strcmp(a, "--help") || !strcmp(a, "--version")
        || !strcmp(a, "--cmake-dir") || !strncmp(a, "--", 2))
        return 0;
    return strlen(a) > 1 && (a[0] == '/' || a[0] == '-') && !exists(a);
}

static int is_compile(int argc, char **argv) {
    if (argc < 1) return 0;
    if (!strcmp(argv[0], "compile")) return 1;
    for (const char *const *c = FXC_COMMANDS; *c; c++)
        if (!strcmp(argv[0], *c)) return 0;
    if (fxc_exe_first(argv[0])) return 1;
    if (!is_file(argv[0])) return 0;
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "-h") && strcmp(argv[i], "--help") && fxc_exe_first(argv[i]))
            return 1;
    return 0;
}

/* os.path.join(a, b) for a relative b */
static void join(buf *b, const char *a, const char *rel) {
    puts_(b, a);
    if (*a && a[strlen(a) - 1] != '/') puts_(b, "/");
    puts_(b, rel);
}

static void server_dir(buf *b) {
    const char *d = getenv("FXC_SERVER_DIR");
    if (d && *d) { puts_(b, d); return; }
    const char *run = getenv("XDG_RUNTIME_DIR");
    if (run && run[0] == '/') { join(b, run, "fxc"); return; }
    buf cache = {0};                        /* codecache.user_cache_dir() */
    const char *c = getenv("FXC_CACHE_DIR");
    if (c && *c) {
        puts_(&cache, c);
    } else {
        const char *xdg = getenv("XDG_CACHE_HOME");
        if (xdg && xdg[0] == '/') {
            join(&cache, xdg, "fxc");
        } else {
            const char *home = getenv("HOME");       /* expanduser("~/.cache") */
            if (!home) fallback("HOME is not set");
            size_t n = strlen(home);
            while (n && home[n - 1] == '/') n--;
            put(&cache, home, n);
            puts_(&cache, "/.cache/fxc");
        }
    }
    join(b, cache.p, "server");
    free(cache.p);
}

/* ---- the request (handover._request, _wait) -------------------------------------------- */

static int g_sock = -1;

static int send_all(int fd, const char *p, size_t n) {
    while (n) {
        ssize_t k = send(fd, p, n, MSG_NOSIGNAL);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return 0;
        p += k;
        n -= (size_t)k;
    }
    return 1;
}

/* n bytes, fewer only at EOF; -1 on an error (a timeout too) */
static ssize_t recv_exact(int fd, unsigned char *p, size_t n) {
    size_t got = 0;
    while (got < n) {
        ssize_t k = recv(fd, p + got, n - got, 0);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) return -1;
        if (k == 0) break;
        got += (size_t)k;
    }
    return (ssize_t)got;
}

/* handover.recv_message: the body of one message into *body (malloc'd); 0 for none. */
static int recv_message(int fd, unsigned char **body, size_t *n) {
    unsigned char head[4];
    if (recv_exact(fd, head, 4) != 4) return 0;
    uint32_t len = (uint32_t)head[0] | (uint32_t)head[1] << 8 | (uint32_t)head[2] << 16 |
                   (uint32_t)head[3] << 24;
    if (len > FXC_MAX_MESSAGE) return 0;
    *body = malloc(len ? len : 1);
    if (!*body) return 0;
    if (recv_exact(fd, *body, len) != (ssize_t)len) { free(*body); return 0; }
    *n = len;
    return 1;
}

static const int FORWARDED[3] = {SIGINT, SIGTERM, SIGHUP};

static int ignored(int sig) {
    struct sigaction sa;
    return sigaction(sig, NULL, &sa) == 0 && !(sa.sa_flags & SA_SIGINFO)
           && sa.sa_handler == SIG_IGN;
}

static volatile sig_atomic_t g_came;     /* the first signal forwarded (handover._wait) */

static void forward(int sig) {
    int saved = errno;
    if (!g_came) g_came = sig;
    unsigned char byte = (unsigned char)sig;
    (void)!send(g_sock, &byte, 1, MSG_NOSIGNAL | MSG_DONTWAIT);
    errno = saved;
}

/* Send the request, take the ack, send the go; returns only once the server has the
   request (every failure before it is a fallback). */
static void request(int sock, part parts[NPARTS]) {
    int cwd = open(".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (cwd < 0) fallback("no current folder");
    struct stat st;
    int fds[4] = {0, 1, 2, cwd};
    for (int i = 0; i < 4; i++)
        if (fstat(fds[i], &st) != 0) fallback("a closed standard stream");
    mode_t mask = umask(022);
    umask(mask);

    buf m = {0};
    put(&m, "\0\0\0\0{", 5);
    m_cstr(&m, "op"); m_cstr(&m, "compile");
    m_cstr(&m, "parts"); m_parts(&m, parts);
    m_cstr(&m, "argv");
    put(&m, "[", 1);
    m_int32(&m, g_argc);
    const char *self = (const char *)getauxval(AT_EXECFN);
    buf argv0 = {0};                /* the console script's sys.argv[0] */
    puts_(&argv0, self ? self : g_argv[0]);
    if (argv0.n >= 4 && !strcmp(argv0.p + argv0.n - 4, ".exe")) argv0.p[argv0.n -= 4] = 0;
    m_str(&m, argv0.p, argv0.n);
    for (int i = 1; i < g_argc; i++) m_cstr(&m, g_argv[i]);
    m_cstr(&m, "env");
    put(&m, "{", 1);
    for (size_t k = 0; k < g_nenv; k++) {
        m_str(&m, g_env[k].entry, g_env[k].klen);
        m_cstr(&m, g_env[k].entry + g_env[k].klen + 1);
    }
    put(&m, "0", 1);
    m_cstr(&m, "umask"); m_int(&m, (long)mask);
    m_cstr(&m, "pid"); m_int(&m, (long)getpid());
    m_cstr(&m, "ignored");
    int nign = 0;
    for (int i = 0; i < 3; i++) nign += ignored(FORWARDED[i]);
    put(&m, "[", 1);
    m_int32(&m, nign);
    for (int i = 0; i < 3; i++)
        if (ignored(FORWARDED[i])) m_int(&m, FORWARDED[i]);
    /* [write_through, line_buffering] of Python's stdout and stderr without -u or
       PYTHONUNBUFFERED (neither is possible here): line-buffered on a tty, stderr always */
    m_cstr(&m, "stdio");
    put(&m, "[", 1);
    m_int32(&m, 2);
    put(&m, "[", 1); m_int32(&m, 2); m_bool(&m, 0); m_bool(&m, isatty(1));
    put(&m, "[", 1); m_int32(&m, 2); m_bool(&m, 0); m_bool(&m, 1);
    put(&m, "0", 1);
    uint32_t len = (uint32_t)(m.n - 4);
    for (int i = 0; i < 4; i++) m.p[i] = (char)(len >> (8 * i));

    struct iovec iov = {m.p, m.n};
    union { char space[CMSG_SPACE(sizeof fds)]; struct cmsghdr align; } ctl;
    memset(&ctl, 0, sizeof ctl);
    struct msghdr msg = {0};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = ctl.space;
    msg.msg_controllen = sizeof ctl.space;
    struct cmsghdr *c = CMSG_FIRSTHDR(&msg);
    c->cmsg_level = SOL_SOCKET;
    c->cmsg_type = SCM_RIGHTS;
    c->cmsg_len = CMSG_LEN(sizeof fds);
    memcpy(CMSG_DATA(c), fds, sizeof fds);
    ssize_t sent;
    g_tried = 1;
    do sent = sendmsg(sock, &msg, MSG_NOSIGNAL); while (sent < 0 && errno == EINTR);
    close(cwd);
    if (sent < 0 || !send_all(sock, m.p + sent, m.n - (size_t)sent))
        fallback("the request could not be sent");
    free(m.p);

    unsigned char *body;
    size_t n;
    reader *r = malloc(sizeof *r);
    if (!r || !recv_message(sock, &body, &n) || !r_message(r, body, n)
        || !truthy(r_get(r, "ok")))
        fallback("no acknowledgement");
    free(body);
    free(r);
    /* the commitment: a child whose ack came too late (this process timed out and runs
       Python) sees EOF instead and exits without running anything */
    if (!send_all(sock, FXC_GO, 1)) fallback("the go could not be sent");
}

/* handover._wait: the child's end, signals forwarded meanwhile. */
static int wait_end(int sock) {
    struct timeval none = {0, 0};
    setsockopt(sock, SOL_SOCKET, SO_RCVTIMEO, &none, sizeof none);
    g_sock = sock;
    struct sigaction before[3], fw;
    int set[3] = {0, 0, 0};
    memset(&fw, 0, sizeof fw);
    fw.sa_handler = forward;        /* no SA_RESTART: recv sees EINTR and goes on */
    sigemptyset(&fw.sa_mask);
    for (int i = 0; i < 3; i++)
        if (!ignored(FORWARDED[i])) set[i] = sigaction(FORWARDED[i], &fw, &before[i]) == 0;
    unsigned char *body = NULL;
    size_t n = 0;
    static reader rd;               /* no allocation to fail once the go is sent */
    reader *r = &rd;
    int got = recv_message(sock, &body, &n), began = 0;
    if (got && r_message(r, body, n) && truthy(r_get(r, FXC_BEGAN))) {
        began = 1;
        free(body);
        got = recv_message(sock, &body, &n);
    }
    for (int i = 0; i < 3; i++)
        if (set[i]) sigaction(FORWARDED[i], &before[i], NULL);
    if (!began) {
        /* nothing of the request ran (the server went away, or the child ended before it
           began, whatever end the server says): a Ctrl-C meant for it is this process's now
           (its disposition is back); else Python compiles it (handover._wait) */
        if (g_came) raise(g_came);
        fallback("the request ended before it began (the server or its child went away)");
    }
    if (got && r_message(r, body, n)) {
        const val *sig = r_get(r, "signal"), *code = r_get(r, "exit");
        if (is_int(sig) && sig->i > 0 && sig->i < NSIG) {
            int s = (int)sig->i;
            fflush(stdout);
            signal(s, SIG_DFL);
            kill(getpid(), s);
            return 128 + s;
        }
        if (is_int(code)) return (int)code->i;
    }
    fprintf(stderr, "fxc: internal error: the compile server went away during the request "
                    "(`fxc server status`; FXC_NO_SERVER=1 compiles in this process)\n");
    return 3;
}

/* ---- main ------------------------------------------------------------------------------ */

/* This environment's key parts and the server name they make (or a fallback, where Python's
   start would differ from the build-time facts); the debug flag and a compile share it. */
static void this_build(part parts[NPARTS], char name[25]) {
    read_env();
    check_python_env();
    key_parts(parts);
    digest(parts, name);
}

static int ends_with(const char *s, const char *tail) {
    size_t n = strlen(s), t = strlen(tail);
    return n >= t && !strcmp(s + n - t, tail);
}

int main(int argc, char **argv) {
    g_argc = argc;
    g_argv = argv;
    if (argc == 2 && !strcmp(argv[1], "--native-client-key")) {
        g_debug = 1;
        part parts[NPARTS];
        char name[25];
        this_build(parts, name);
        buf folder = {0}, m = {0};
        server_dir(&folder);
        m_parts(&m, parts);
        printf("%s\n%s\n", name, folder.p);
        fwrite(m.p, 1, m.n, stdout);
        return 0;
    }
    /* the cheap checks first: a line that is not a compile, no server folder */
    if (argc < 2 || !is_compile(argc - 1, argv + 1)) fallback("not a compile line");
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--no-server")) fallback("--no-server");
    const char *off = getenv(FXC_NO_SERVER_ENV);
    if (off && *off && strcmp(off, "0")) fallback("FXC_NO_SERVER");
    buf folder = {0};
    server_dir(&folder);
    DIR *dir = opendir(folder.p);
    if (!dir) fallback("no server folder");
    buf socks = {0};                /* the .sock names, each ended by a NUL */
    struct dirent *e;
    while ((e = readdir(dir)))
        if (ends_with(e->d_name, ".sock")) put(&socks, e->d_name, strlen(e->d_name) + 1);
    closedir(dir);
    if (!socks.n) fallback("no socket in the server folder");
    struct stat st;
    if (stat(folder.p, &st) != 0 || st.st_uid != getuid() || (st.st_mode & 077)
        || !S_ISDIR(st.st_mode))
        fallback("the server folder is not private");

    part parts[NPARTS];
    char name[25];
    this_build(parts, name);
    char sock_name[32];
    snprintf(sock_name, sizeof sock_name, "%s.sock", name);
    int found = 0;
    for (size_t i = 0; i < socks.n && !found; i += strlen(socks.p + i) + 1)
        found = !strcmp(socks.p + i, sock_name);
    if (!found) fallback("no server for this build");   /* Python looks for a "w" one */

    buf path = {0};
    join(&path, folder.p, sock_name);
    struct sockaddr_un addr = {0};
    addr.sun_family = AF_UNIX;
    if (path.n >= sizeof addr.sun_path) fallback("the socket path is too long");
    memcpy(addr.sun_path, path.p, path.n + 1);
    int sock = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (sock < 0) fallback("no socket");
    struct timeval ack = {FXC_ACK_TIMEOUT_S, 0};
    setsockopt(sock, SOL_SOCKET, SO_RCVTIMEO, &ack, sizeof ack);
    setsockopt(sock, SOL_SOCKET, SO_SNDTIMEO, &ack, sizeof ack);
    int rc;
    do rc = connect(sock, (struct sockaddr *)&addr, sizeof addr); while (rc < 0 && errno == EINTR);
    if (rc != 0) { close(sock); fallback("the server does not answer"); }
    struct ucred cred;
    socklen_t clen = sizeof cred;
    if (getsockopt(sock, SOL_SOCKET, SO_PEERCRED, &cred, &clen) != 0 || cred.uid != getuid()) {
        close(sock);
        fallback("the socket is another user's");
    }
    request(sock, parts);
    int code = wait_end(sock);
    close(sock);
    return code;
}
