<!-- Mitsuba 3: obj (with normals), ply with face_normals, serialized (written by the test,
     without normals: Mitsuba computes them), flip_normals (on an emitter: two-sided, noted;
     elsewhere: noted), bitmap textures (on an OBJ, whose v Mitsuba flips, and on a sphere) and
     a checkerboard, an envmap, fov_axis larger, a tent rfilter, a stratified sampler and bdpt.
     m_mesh.toml is what it means. -->
<scene version="3.0.0">
    <integrator type="bdpt"><integer name="max_depth" value="5"/></integrator>
    <sensor type="perspective">
        <float name="fov" value="60"/>
        <string name="fov_axis" value="larger"/>
        <transform name="to_world"><lookat origin="0, 1.5, 5" target="0, -0.5, 0" up="0, 1, 0"/></transform>
        <sampler type="stratified"><integer name="sample_count" value="4"/></sampler>
        <film type="hdrfilm">
            <integer name="width" value="12"/>
            <integer name="height" value="16"/>
            <rfilter type="tent"/>
        </film>
    </sensor>
    <texture type="bitmap" id="picture"><string name="filename" value="tex.png"/></texture>
    <shape type="obj">
        <string name="filename" value="quad.obj"/>
        <bsdf type="diffuse"><ref name="reflectance" id="picture"/></bsdf>
    </shape>
    <shape type="ply">
        <string name="filename" value="tri.ply"/>
        <boolean name="face_normals" value="true"/>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.8, 0.8, 0.2"/>
                <rgb name="color1" value="0.1, 0.1, 0.5"/>
                <transform name="to_uv"><scale x="2" y="2"/></transform>
            </texture>
        </bsdf>
    </shape>
    <shape type="serialized">
        <string name="filename" value="quad.serialized"/>
        <transform name="to_world"><scale value="0.5"/><translate x="1" y="0" z="-0.5"/></transform>
        <bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.6, 0.2"/></bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="0.2" y="-0.6" z="0.8"/>
        <float name="radius" value="0.4"/>
        <boolean name="flip_normals" value="true"/>
        <bsdf type="diffuse"><ref name="reflectance" id="picture"/></bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world"><scale value="0.3"/><rotate x="1" angle="-90"/><translate y="1.2"/></transform>
        <boolean name="flip_normals" value="true"/>
        <emitter type="area"><rgb name="radiance" value="6"/></emitter>
    </shape>
    <emitter type="envmap">
        <string name="filename" value="tex.png"/>
        <float name="scale" value="0.5"/>
        <transform name="to_world"><rotate y="1" angle="90"/></transform>
    </emitter>
</scene>
