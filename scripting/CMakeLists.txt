bsvr_module(NAME bsvr_scripting DEPS bsvr_core)
# Lua 5.4 (Debian liblua5.4-dev) is private to this module: no Lua type reaches a public header.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LUA54 REQUIRED IMPORTED_TARGET lua5.4)
target_link_libraries(bsvr_scripting PRIVATE PkgConfig::LUA54)
