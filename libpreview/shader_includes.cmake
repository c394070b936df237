# resolve_includes(TEXT_VAR): each line `// @include NAME` of the shader text in TEXT_VAR is replaced by the
# file NAME, looked up in the list INCLUDE_DIRS. Used by embed_shaders.cmake (the sources compiled into the
# library) and tests/shaders/validate_shaders.cmake (the same sources checked by glslangValidator).
function(resolve_includes text_var)
    set(text "${${text_var}}")
    string(REGEX MATCHALL "// @include [^\n]+" lines "${text}")
    foreach(line ${lines})
        string(REGEX REPLACE "// @include " "" name "${line}")
        string(STRIP "${name}" name)
        set(found "")
        foreach(dir ${INCLUDE_DIRS})
            if(NOT found AND EXISTS "${dir}/${name}")
                set(found "${dir}/${name}")
            endif()
        endforeach()
        if(NOT found)
            message(FATAL_ERROR "embed_shaders: ${name} not found in ${INCLUDE_DIRS}")
        endif()
        file(READ "${found}" body)
        string(REPLACE "${line}" "// ---- ${name} ----\n${body}// ---- end of ${name} ----" text "${text}")
    endforeach()
    set(${text_var} "${text}" PARENT_SCOPE)
endfunction()

# es_source(TEXT_VAR HEADER_FILE): the resolved GLSL 4.50 shader text in TEXT_VAR turned into its GLSL ES 3.00
# variant: its first line (`#version 450 core`) replaced by the file HEADER_FILE (es_header.glsl: the version,
# the precision statements). The sources are written so that this is the only change (GL_ES guards the rest).
function(es_source text_var header_file)
    set(text "${${text_var}}")
    string(FIND "${text}" "\n" eol)
    math(EXPR body_start "${eol} + 1")
    string(SUBSTRING "${text}" 0 ${eol} version_line)
    if(NOT version_line STREQUAL "#version 450 core")
        message(FATAL_ERROR "es_source: the shader does not start with #version 450 core")
    endif()
    string(SUBSTRING "${text}" ${body_start} -1 body)
    file(READ "${header_file}" header)
    set(${text_var} "${header}${body}" PARENT_SCOPE)
endfunction()
