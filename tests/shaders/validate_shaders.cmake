# Every shader variant the renderer can build, checked by glslangValidator (Debian glslang-tools), the
# reference compiler, not only the one Mesa driver the other tests run: impostor.frag with every value of
# the defines the renderer puts after its #version line (impostor_renderer.cpp), IMPOSTOR_INSTRUMENT 0 (what
# a port compiles) among them, and the other stages as they are; and the GLSL ES 3.00 variants a port to WebGL2
# or OpenGL ES compiles (es_source: every impostor.frag variant with IMPOSTOR_INSTRUMENT 0, impostor.vert and
# the occlusion pre-pass), so a change that breaks the port fails here.
#   cmake -DSOURCE=<repo> -DWORK=<folder> -P tests/shaders/validate_shaders.cmake
include(${SOURCE}/libpreview/shader_includes.cmake)
set(INCLUDE_DIRS "${SOURCE}/libpreview/shaders;${SOURCE}/libtrace/include/libtrace")
find_program(GLSLANG glslangValidator)
if(NOT GLSLANG)
    message("shaders: skipped: glslangValidator is not installed (.ci/setup installs glslang-tools)")
    return()
endif()
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
# Each source is written to its own file; glslangValidator compiles them all in one run (0.03 s a source,
# against 0.24 s for a process each), and only when that run fails is each compiled alone to name the ones
# it refuses.
set(files "")
set(labels "")
function(check stage text label)
    list(LENGTH files n)
    set(file ${WORK}/source-${n}.${stage})
    file(WRITE ${file} "${text}")
    set(files ${files} ${file} PARENT_SCOPE)
    set(labels ${labels} "${label}" PARENT_SCOPE)
endfunction()
set(es_header ${SOURCE}/libpreview/shaders/es_header.glsl)
foreach(name impostor.vert occluder.vert occluder.frag mesh.vert mesh.frag)
    file(READ ${SOURCE}/libpreview/shaders/${name} text)
    resolve_includes(text)
    string(REGEX REPLACE ".*[.]" "" stage "${name}")
    check(${stage} "${text}" ${name})
    if(NOT name MATCHES "^mesh")
        es_source(text ${es_header})
        check(${stage} "${text}" "${name} (GLSL ES 3.00)")
    endif()
endforeach()
file(READ ${SOURCE}/libpreview/shaders/impostor.frag es_frag)
resolve_includes(es_frag)
es_source(es_frag ${es_header})
string(FIND "${es_frag}" "precision highp usampler2D;\n" es_eol)
string(LENGTH "precision highp usampler2D;\n" es_len)
math(EXPR es_body_start "${es_eol} + ${es_len}")
string(SUBSTRING "${es_frag}" 0 ${es_body_start} es_head)
string(SUBSTRING "${es_frag}" ${es_body_start} -1 es_body)
file(READ ${SOURCE}/libpreview/shaders/impostor.frag frag)
resolve_includes(frag)
string(FIND "${frag}" "\n" eol)
math(EXPR body_start "${eol} + 1")
string(SUBSTRING "${frag}" 0 ${body_start} version_line)
string(SUBSTRING "${frag}" ${body_start} -1 body)
foreach(instrument 0 1)
    foreach(mode 0 1 2)
        foreach(shadows 0 1)
            foreach(smooth 0 1)
                foreach(axes 1 2 3)
                    foreach(march 0 1)
                        foreach(far 0 1)
                            set(defines "#define IMPOSTOR_INSTRUMENT ${instrument}\n#define IMPOSTOR_MODE ${mode}\n#define IMPOSTOR_SHADOWS ${shadows}\n#define IMPOSTOR_SMOOTH ${smooth}\n#define IMPOSTOR_AXES ${axes}\n#define IMPOSTOR_MARCH ${march}\n#define IMPOSTOR_FAR ${far}\n")
                            check(frag "${version_line}${defines}${body}"
                                  "impostor.frag instrument=${instrument} mode=${mode} shadows=${shadows} smooth=${smooth} axes=${axes} march=${march} far=${far}")
                            if(instrument EQUAL 0)
                                check(frag "${es_head}${defines}${es_body}"
                                      "impostor.frag (GLSL ES 3.00) mode=${mode} shadows=${shadows} smooth=${smooth} axes=${axes} march=${march} far=${far}")
                            endif()
                        endforeach()
                    endforeach()
                endforeach()
            endforeach()
        endforeach()
    endforeach()
endforeach()
# The port's own switches (es_header.glsl): the dithered fade (both stages), the depth-only shadow pass,
# whose depthColor the port appends, and verify's outputs.
file(READ ${SOURCE}/libpreview/shaders/impostor.vert es_vert)
resolve_includes(es_vert)
es_source(es_vert ${es_header})
string(REPLACE "precision highp usampler2D;\n" "precision highp usampler2D;\n#define IMPOSTOR_DITHER\n" es_vert_dither "${es_vert}")
check(vert "${es_vert_dither}" "impostor.vert (GLSL ES 3.00) IMPOSTOR_DITHER")
foreach(axes 1 3)
    foreach(smooth 0 1)
        set(defines "#define IMPOSTOR_MODE 0\n#define IMPOSTOR_SMOOTH ${smooth}\n#define IMPOSTOR_AXES ${axes}\n")
        check(frag "${es_head}${defines}#define IMPOSTOR_DITHER\n#define IMPOSTOR_SCENE_LIGHTS\n${es_body}"
              "impostor.frag (GLSL ES 3.00) IMPOSTOR_DITHER IMPOSTOR_SCENE_LIGHTS axes=${axes} smooth=${smooth}")
        check(frag "${es_head}${defines}#define IMPOSTOR_DEPTH_ONLY\n${es_body}\nvec4 depthColor(float d) { return vec4(d); }\n"
              "impostor.frag (GLSL ES 3.00) IMPOSTOR_DEPTH_ONLY axes=${axes} smooth=${smooth}")
        foreach(output 1 2)
            check(frag "${es_head}${defines}#define IMPOSTOR_OUTPUT ${output}\n${es_body}"
                  "impostor.frag (GLSL ES 3.00) IMPOSTOR_OUTPUT ${output} axes=${axes} smooth=${smooth}")
        endforeach()
        # Block maps' octahedral normals (--textures bc: 1, astc: 2), both targets.
        foreach(oct 1 2)
            check(frag "${version_line}#define IMPOSTOR_INSTRUMENT 1\n#define IMPOSTOR_SHADOWS 0\n#define IMPOSTOR_MARCH 1\n#define IMPOSTOR_FAR 0\n${defines}#define IMPOSTOR_NORMAL_OCT ${oct}\n${body}"
                  "impostor.frag IMPOSTOR_NORMAL_OCT ${oct} axes=${axes} smooth=${smooth}")
            check(frag "${es_head}${defines}#define IMPOSTOR_NORMAL_OCT ${oct}\n${es_body}"
                  "impostor.frag (GLSL ES 3.00) IMPOSTOR_NORMAL_OCT ${oct} axes=${axes} smooth=${smooth}")
        endforeach()
        # Sparse layers (the preview's, per atlas: libpreview's sparseDefines): depth alone and with the
        # normals and albedo, nearest and bilinear pages, --normal-lod's whole normals.
        set(sparse "#define IMPOSTOR_SPARSE 1\n#define IMPOSTOR_WHOLE1 2\n#define IMPOSTOR_WHOLE2 4\n#define IMPOSTOR_POOL_SIDE 128.0\n#define IMPOSTOR_MAP_POOL_SIDE 512.0\n")
        foreach(bilinear "" "#define IMPOSTOR_SPARSE_BILINEAR 1\n" "#define IMPOSTOR_SPARSE_MAPS 1\n"
                "#define IMPOSTOR_SPARSE_MAPS 1\n#define IMPOSTOR_MAP_PAGE 12\n"
                "#define IMPOSTOR_SPARSE_MAPS 1\n#define IMPOSTOR_SPARSE_BILINEAR 1\n#define IMPOSTOR_NORMALS_WHOLE 1\n"
                "#define IMPOSTOR_WHOLE_PAIRS 1\n" "#define IMPOSTOR_WHOLE_PAIRS 1\n#define IMPOSTOR_DEPTH_IN_PYRAMID 1\n")
            check(frag "${version_line}#define IMPOSTOR_INSTRUMENT 1\n#define IMPOSTOR_SHADOWS 0\n#define IMPOSTOR_MARCH 1\n#define IMPOSTOR_FAR 0\n${defines}${sparse}${bilinear}${body}"
                  "impostor.frag IMPOSTOR_SPARSE axes=${axes} smooth=${smooth} ${bilinear}")
        endforeach()
        # The first slice read from the pyramid (libbake::firstSliceInPyramid), at most four layers, both targets.
        check(frag "${version_line}#define IMPOSTOR_INSTRUMENT 1\n#define IMPOSTOR_SHADOWS 0\n#define IMPOSTOR_MARCH 1\n#define IMPOSTOR_FAR 0\n${defines}#define IMPOSTOR_DEPTH_IN_PYRAMID 1\n${body}"
              "impostor.frag IMPOSTOR_DEPTH_IN_PYRAMID axes=${axes} smooth=${smooth}")
        check(frag "${es_head}${defines}#define IMPOSTOR_DEPTH_IN_PYRAMID 1\n${es_body}"
              "impostor.frag (GLSL ES 3.00) IMPOSTOR_DEPTH_IN_PYRAMID axes=${axes} smooth=${smooth}")
    endforeach()
endforeach()
list(LENGTH files checked)
execute_process(COMMAND ${GLSLANG} ${files} RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
if(NOT rc EQUAL 0)
    set(failed "")
    foreach(file label IN ZIP_LISTS files labels)
        execute_process(COMMAND ${GLSLANG} ${file} RESULT_VARIABLE one OUTPUT_VARIABLE out ERROR_VARIABLE out)
        if(NOT one EQUAL 0)
            string(REGEX MATCH "ERROR: [^\n]+" first "${out}")
            string(APPEND failed "\n  ${label}: ${first}")
        endif()
    endforeach()
    message(FATAL_ERROR "shaders: glslangValidator refused these of ${checked} sources:${failed}")
endif()
message("shaders: ${checked} sources compile with glslangValidator")
