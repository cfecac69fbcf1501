# The C example against the static library of flowmppi-capi.
#   make          builds target/release/libflowmppi.a (cargo) and ./episode (the system C compiler)
#   make check    runs every firmware configuration and compares with firmware/expected/
ROOT    := ../..
CARGO   ?= cargo
CC      ?= cc
CFLAGS  ?= -O2 -std=c11 -Wall -Wextra -Wpedantic -Werror
# cargo's target directory: $CARGO_TARGET_DIR (absolute) when set, else the workspace's.
TARGET_DIR ?= $(if $(CARGO_TARGET_DIR),$(CARGO_TARGET_DIR),$(ROOT)/target)
LIB     := $(TARGET_DIR)/release/libflowmppi.a
# What a Rust static library needs from the system (`cargo rustc -- --print native-static-libs`).
LDLIBS  := -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc

.PHONY: all check clean lib
all: episode

# cargo decides whether the library is up to date.
lib:
	cd $(ROOT) && $(CARGO) build -p flowmppi-capi --release $(CARGO_FLAGS)

$(LIB): lib

episode: episode.c $(ROOT)/capi/include/flowmppi.h $(LIB)
	$(CC) $(CFLAGS) -I$(ROOT)/capi/include -o $@ episode.c $(LIB) $(LDLIBS)

check: episode
	./check.sh

clean:
	rm -f episode
