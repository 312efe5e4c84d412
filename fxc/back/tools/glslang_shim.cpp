// One function beside glslang's C API in libfxcglslang.so (the Makefile's glslanglib rule
// compiles this file into it; fxc/back/tools/glslang_lib.py calls it where present).
//
// glslang's C API can only parse what glslang_shader_preprocess made: glslang_shader_parse
// compiles the preprocessed text. Each of the two calls builds the shader's
// resource-dependent built-ins again and runs the preprocessor (about half of what glslang
// does per shader of a pass). glslangValidator parses the source itself, in one call;
// fxc_glslang_shader_parse does the same: TShader::parse on the text glslang_shader_create
// set (its setStrings keeps a pointer to the glslang_input_t's code, which the caller keeps
// alive), with the arguments glslang_shader_parse passes.
#include <string>

#include <glslang/Include/glslang_c_interface.h>
#include <glslang/Public/ShaderLang.h>

// glslang 12's glslang_c_interface.cpp defines the handle so (the TShader first).
struct glslang_shader_s {
    glslang::TShader* shader;
    std::string preprocessedGLSL;
};

extern "C" GLSLANG_EXPORT int fxc_glslang_shader_parse(glslang_shader_t* shader,
                                                       const glslang_input_t* input)
{
    // glslang_c_shader_types.h's profile and message bits are EProfile's and EShMessages'
    // (glslang_c_interface.cpp's c_shader_profile / c_shader_messages map them bit for bit).
    return shader->shader->parse(reinterpret_cast<const TBuiltInResource*>(input->resource),
                                 input->default_version,
                                 static_cast<EProfile>(input->default_profile),
                                 input->force_default_version_and_profile != 0,
                                 input->forward_compatible != 0,
                                 static_cast<EShMessages>(input->messages));
}
