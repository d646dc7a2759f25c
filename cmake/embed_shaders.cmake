# Writes a header with each shaders/*.glsl as a string constant: kShader_<stem>.
set(content "#pragma once\n// Generated from shaders/*.glsl; do not edit.\n")
separate_arguments(files UNIX_COMMAND "${SHADERS}")
foreach(file ${files})
  get_filename_component(stem ${file} NAME_WE)
  file(READ ${file} text)
  string(APPEND content "inline constexpr const char* kShader_${stem} = R\"glsl(${text})glsl\";\n")
endforeach()
file(WRITE ${OUT} "${content}")
