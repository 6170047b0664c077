# eulerlab template (C): builds libeuler.so for `eulerlab check lib:./libeuler.so --seq {{SEQ}}`.
# No -ffast-math: it breaks NaN handling and the last bits that eulerlab's precision check measures.
CC ?= cc
CFLAGS ?= -O2 -Wall -Wextra -std=c11
LIB = libeuler.so

$(LIB): euler.c
	$(CC) $(CFLAGS) -fPIC -shared -o $@ euler.c -lm

clean:
	rm -f $(LIB)

.PHONY: clean
