// The one JSON reading layer for the files people write by hand: the scene (solver/sim/scene_loader.h)
// and its render block (render/render_settings.h). JSON text is RFC 8259, read with nlohmann-json;
// every message names the file and the RFC 6901 pointer of the offending value, "FILE:
// /domain/voxel_size: expected a positive number of meters, got -0.1", and unknown or duplicate
// keys are errors, as pbrt-v4 reports the parameters nothing read (paramdict.cpp). It lives in
// solver/io, with the other file formats, and not in solver/sim, so that render/ reads its block
// without the solver's headers; solver/core stays header-only and free of nlohmann-json.
#pragma once

#include <cstddef>
#include <functional>
#include <initializer_list>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "solver/core/vec3.h"

namespace stoke {

// RFC 6901: "~" becomes "~0" and "/" becomes "~1".
std::string escapeToken(const std::string& key);
std::string childPointer(const std::string& ptr, const std::string& key);
std::string childPointer(const std::string& ptr, size_t index);

// The offending value as JSON text, cut short so that a whole sub-object never floods a message.
std::string dumpShort(const nlohmann::json& v);
// A number in a message: "%.6g".
std::string formatNumber(double x);
// "\"a\", \"b\", \"c\"".
std::string quotedList(std::initializer_list<const char*> names);

// Whether a number read is allowed; the reader names the value in the message when it is not.
using NumberCheck = std::function<bool(double)>;

// Typed reads of the values of one file. Each throws SceneError "FILE: POINTER: expected PHRASE,
// got VALUE" when the value is not what the phrase says.
class JsonReader {
public:
    explicit JsonReader(std::string file) : mFile(std::move(file)) {}
    const std::string& file() const { return mFile; }

    // The text as a JSON document: a syntax error is "FILE: invalid JSON at line L, column C:
    // REASON", a key given twice in one object "FILE: POINTER: duplicate key" (nlohmann would keep
    // the last one silently).
    nlohmann::json parse(const std::string& text) const;

    // An empty pointer (the document itself) is written "/".
    [[noreturn]] void fail(const std::string& ptr, const std::string& what) const;
    [[noreturn]] void expected(const std::string& ptr, const std::string& phrase, const nlohmann::json& got) const;

    // A finite number that fits a float and satisfies `ok`. It comes back as the double the text
    // holds, not rounded: a caller that stores a float rounds once, at the store, so each value is
    // the float nearest the text, and a check such as "> previous key" compares the text's values.
    double number(const nlohmann::json& v, const std::string& ptr, const std::string& phrase,
                  const NumberCheck& ok) const;
    // An integer in [lo, hi]; an unsigned value past `hi` is caught before it wraps to a signed one.
    long long integer(const nlohmann::json& v, const std::string& ptr, const std::string& phrase, long long lo,
                      long long hi) const;
    // An array of 3 numbers, each as number() reads it, rounded to floats.
    Vec3 vec3(const nlohmann::json& v, const std::string& ptr, const std::string& phrase, const NumberCheck& ok) const;
    // The same with the phrase "an array of 3 numbers (UNIT)" and any finite components.
    Vec3 vec3(const nlohmann::json& v, const std::string& ptr, const char* unit) const;
    // The index of the string v among `names`.
    int choice(const nlohmann::json& v, const std::string& ptr, std::initializer_list<const char*> names) const;
    bool boolean(const nlohmann::json& v, const std::string& ptr) const;

private:
    std::string mFile;
};

// A JSON object at a pointer, whose keys are checked against an allowed list.
class JsonObject {
public:
    JsonObject(const JsonReader& r, const nlohmann::json& v, std::string ptr, const char* phrase = "a JSON object");
    JsonObject(const JsonReader& r, const nlohmann::json& v, std::string ptr,
               std::initializer_list<const char*> allowed, const char* phrase = "a JSON object");

    // For objects whose keys depend on one of them (a shape's "type"): the first key not in
    // `allowed` is "POINTER/KEY: unknown key (expected one of: a, b, c)".
    void allowOnly(std::initializer_list<const char*> allowed) const;

    const nlohmann::json* find(const char* key) const;
    bool has(const char* key) const { return find(key) != nullptr; }
    const nlohmann::json& require(const char* key) const;
    std::string child(const std::string& key) const { return childPointer(mPtr, key); }
    const std::string& ptr() const { return mPtr; }

private:
    const JsonReader& mR;
    const nlohmann::json& mV;
    std::string mPtr;
};

// Reads the optional key into `out` with `read(value, pointer)`; an absent key leaves the default.
template <class T, class F>
void readOptional(const JsonObject& o, const char* key, T* out, F&& read)
{
    if (const nlohmann::json* v = o.find(key)) {
        *out = static_cast<T>(read(*v, o.child(key)));
    }
}

}  // namespace stoke
