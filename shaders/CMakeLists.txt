# Compiles shaders/*.comp to SPIR-V at build time and embeds the words in the library sio_shaders.
# A shader that does not compile fails the build; #include'd .glsl headers are tracked through depfiles.
# Variants of one source are listed in shaders.cmake with their defines; each gets its own registry name.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

set(SIO_SHADER_GEN "${CMAKE_CURRENT_BINARY_DIR}/gen")
file(MAKE_DIRECTORY "${SIO_SHADER_GEN}")
set(SIO_SHADER_SOURCES "")
set(SIO_SHADER_NAMES "")

# sio_shader(<registry name> <source.comp> [DEFINES A=1 B=2])
function(sio_shader name source)
  cmake_parse_arguments(A "" "" "DEFINES" ${ARGN})
  set(src "${CMAKE_CURRENT_SOURCE_DIR}/${source}")
  set(spv "${SIO_SHADER_GEN}/${name}.spv")
  set(hdr "${SIO_SHADER_GEN}/${name}.spv.h")
  set(cpp "${SIO_SHADER_GEN}/${name}.cpp")
  set(defs "")
  foreach(d IN LISTS A_DEFINES)
    list(APPEND defs "-D${d}")
  endforeach()
  string(MAKE_C_IDENTIFIER "kSpv_${name}" var)
  add_custom_command(
    OUTPUT "${hdr}"
    COMMAND "${GLSLANG_VALIDATOR}" --quiet --target-env vulkan1.2 -S comp ${defs}
            -I${CMAKE_CURRENT_SOURCE_DIR} --depfile "${hdr}.d" --vn ${var} -o "${hdr}" "${src}"
    DEPENDS "${src}"
    DEPFILE "${hdr}.d"
    COMMENT "glslang ${name}"
    VERBATIM)
  file(WRITE "${cpp}.in"
    "#include <cstdint>\n#include <span>\n#include \"${name}.spv.h\"\n"
    "namespace shaders { std::span<const uint32_t> spv_${var}() { return {${var}, sizeof(${var}) / 4}; } }\n")
  configure_file("${cpp}.in" "${cpp}" COPYONLY)
  set_source_files_properties("${cpp}" PROPERTIES OBJECT_DEPENDS "${hdr}")
  set(SIO_SHADER_SOURCES ${SIO_SHADER_SOURCES} "${cpp}" PARENT_SCOPE)
  set(SIO_SHADER_NAMES ${SIO_SHADER_NAMES} "${name}" PARENT_SCOPE)
endfunction()

include(shaders.cmake)

# The registry: name -> SPIR-V words.
set(reg "${SIO_SHADER_GEN}/registry.cpp")
set(decls "")
set(rows "")
foreach(n IN LISTS SIO_SHADER_NAMES)
  string(MAKE_C_IDENTIFIER "kSpv_${n}" var)
  string(APPEND decls "std::span<const uint32_t> spv_${var}();\n")
  string(APPEND rows "        {\"${n}\", &spv_${var}},\n")
endforeach()
file(WRITE "${reg}.in"
  "#include \"shaders/registry.h\"\n#include <array>\n#include <utility>\n#include <string_view>\n"
  "namespace shaders {\n${decls}\nnamespace {\n"
  "using Getter = std::span<const uint32_t> (*)();\n"
  "const std::pair<std::string_view, Getter> kTable[] = {\n${rows}        {\"\", nullptr}};\n}\n"
  "std::span<const uint32_t> find(std::string_view name) {\n"
  "    for (const auto& [n, g] : kTable) if (g && n == name) return g();\n    return {};\n}\n"
  "std::vector<std::string_view> names() {\n    std::vector<std::string_view> out;\n"
  "    for (const auto& [n, g] : kTable) if (g) out.push_back(n);\n    return out;\n}\n}\n")
configure_file("${reg}.in" "${reg}" COPYONLY)

add_library(sio_shaders STATIC ${SIO_SHADER_SOURCES} "${reg}")
set(shader_inc "${CMAKE_BINARY_DIR}/include/sio_shaders")
file(MAKE_DIRECTORY "${shader_inc}")
if(NOT EXISTS "${shader_inc}/shaders")
  file(CREATE_LINK "${CMAKE_CURRENT_SOURCE_DIR}" "${shader_inc}/shaders" SYMBOLIC)
endif()
target_include_directories(sio_shaders PUBLIC "${shader_inc}" PRIVATE "${SIO_SHADER_GEN}")
