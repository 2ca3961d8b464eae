// The render block (render/render_settings.h) on arbitrary JSON text: settings or a SceneError.
// A whole scene file is accepted too (its "render" object is what gets parsed), so the shipped
// scenes serve as seeds.
#include <nlohmann/json.hpp>

#include "render/render_settings.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    std::string text(reinterpret_cast<const char*>(data), size);
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("render")) text = j["render"].dump();
    stoke::fuzz::refusalsAreFine([&] { (void)stoke::parseRenderSettings(text, "render.json"); });
    return 0;
}
