# Builds the example C plugin against the committed header include/towsteer_plugin.h.
CC ?= cc
CFLAGS ?= -std=c99 -Wall -Wextra -Werror -pedantic -O2
INCLUDE = ../../include

libhalton_plugin.so: halton_plugin.c $(INCLUDE)/towsteer_plugin.h
	$(CC) $(CFLAGS) -fPIC -shared -I$(INCLUDE) $< -o $@

clean:
	rm -f libhalton_plugin.so

.PHONY: clean
