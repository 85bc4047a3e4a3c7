#pragma once

// The database schema and its migrations, numbered by PRAGMA user_version (DESIGN §4).

#include "server/storage/sqlite.h"

namespace guk::storage {

// The user_version this build writes and understands: the number of migrations.
int LatestSchemaVersion();

// PRAGMA user_version of the open database (0 for a new file).
int SchemaVersion(Db& db);

// Applies every migration the database has not seen yet, each in its own transaction that also
// bumps user_version, so a crash leaves the file at a whole version. Safe to call on every open
// and from several connections at once. Throws DbError when the file was written by a newer
// build (its user_version is above LatestSchemaVersion()).
void Migrate(Db& db);

}  // namespace guk::storage
