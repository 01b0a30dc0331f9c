/* A PyBullet plugin that hands its physics server's in-process C-API client to the host.

   PyBullet gives every plugin a client of the server that loaded it (b3PluginContext's first
   member); anthro_stack.sim.capi reads it with anthro_capi_client() right after loadPlugin and
   calls PyBullet's C API with it from compiled per-tick code. Nothing else happens here: no
   per-tick callbacks, no state of the physics. Built by anthro_stack.sim.capi with the
   system's C compiler; SHARED_MEMORY_MAGIC is the plugin ABI version of PyBullet 3.2.x
   (SharedMemoryPublic.h): a PyBullet with another one refuses the plugin, and the stack keeps
   its Python path. */

#define API __attribute__((visibility("default")))
#ifndef SHARED_MEMORY_MAGIC
#define SHARED_MEMORY_MAGIC 202010061
#endif

struct b3PluginContext {
    void* m_physClient; /* the only member read (the first of PyBullet's struct) */
};

static void* last_client = 0;

API int initPlugin_anthroCapi(struct b3PluginContext* context) {
    last_client = context->m_physClient;
    return SHARED_MEMORY_MAGIC;
}

API void exitPlugin_anthroCapi(struct b3PluginContext* context) { (void)context; }

API int executePluginCommand_anthroCapi(struct b3PluginContext* context, const void* arguments) {
    (void)arguments;
    last_client = context->m_physClient;
    return 0;
}

/* The client of the server that last loaded (or executed) this plugin. */
API void* anthro_capi_client(void) { return last_client; }
