# Builds the example C plugin against the committed header include/towsteer_plugin.h, named
# libtowsteer_plugin_*.so so that `towsteer ... --plugin-dir examples/plugin-c` opens it.
CC ?= cc
CFLAGS ?= -std=c99 -Wall -Wextra -Werror -pedantic -O2
INCLUDE = ../../include

libtowsteer_plugin_halton.so: halton_plugin.c $(INCLUDE)/towsteer_plugin.h
	$(CC) $(CFLAGS) -fPIC -shared -I$(INCLUDE) $< -o $@

clean:
	rm -f libtowsteer_plugin_halton.so

.PHONY: clean
