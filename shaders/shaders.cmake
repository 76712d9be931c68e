# Every shader variant: sio_shader(<registry name> <source> [DEFINES ...]).
