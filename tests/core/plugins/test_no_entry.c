/* A shared library that is not a Fountain plugin (no entry symbol). */
int fountain_something_else(void) { return 42; }
